// The core enums' names (core/voxel_type.h, core/split_names.h): every name parses back to its
// value, the canonical name is the printed one, and an unknown name is an error that names the
// flag or key and lists what is accepted.

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/split_names.h"
#include "core/voxel_type.h"
#include "tests/support/error_of.h"

namespace svx {
namespace {

using svx::testing::error_of;

TEST(CoreEnumNames, EveryNameRoundTrips) {
  for (TwoMeansSolver v : {TwoMeansSolver::kLloyd, TwoMeansSolver::kExact})
    EXPECT_EQ(parse_solver(solver_name(v), "--solver"), v);
  for (SplitChoice v : {SplitChoice::kError, SplitChoice::kThreshold})
    EXPECT_EQ(parse_split_choice(split_choice_name(v), "--construction"), v);
  for (InnerResample v : {InnerResample::kMean, InnerResample::kDominant})
    EXPECT_EQ(parse_inner_resample(inner_resample_name(v), "--inner-resample"), v);
  for (SplitValues v : {SplitValues::kMedian, SplitValues::kMean})
    EXPECT_EQ(parse_split_values(split_values_name(v), "--inner-values"), v);
  for (VoxelType v : {VoxelType::kU8, VoxelType::kU16, VoxelType::kI16, VoxelType::kF32})
    EXPECT_EQ(parse_voxel_type(voxel_type_name(v), "--type"), v);
  for (ByteOrder v : {ByteOrder::kLittle, ByteOrder::kBig})
    EXPECT_EQ(parse_byte_order(byte_order_name(v), "--byte-order"), v);
}

// The names the database's metadata and the work directory's plan.json hold: changing one
// changes the bytes of every database (and makes old checkpoints look foreign).
TEST(CoreEnumNames, CanonicalNamesAreTheWrittenOnes) {
  EXPECT_EQ(solver_name(TwoMeansSolver::kLloyd), "lloyd");
  EXPECT_EQ(solver_name(TwoMeansSolver::kExact), "exact");
  EXPECT_EQ(split_choice_name(SplitChoice::kError), "error");
  EXPECT_EQ(split_choice_name(SplitChoice::kThreshold), "threshold");
  EXPECT_EQ(inner_resample_name(InnerResample::kMean), "mean");
  EXPECT_EQ(inner_resample_name(InnerResample::kDominant), "dominant");
  EXPECT_EQ(split_values_name(SplitValues::kMedian), "median");
  EXPECT_EQ(split_values_name(SplitValues::kMean), "mean");
}

TEST(CoreEnumNames, UnknownNamesSayWhatIsAccepted) {
  EXPECT_EQ(error_of([] { parse_solver("kmeans", "--solver"); }),
            "--solver kmeans: expected lloyd or exact");
  EXPECT_EQ(error_of([] { parse_split_choice("best", "--construction"); }),
            "--construction best: expected error or threshold");
  EXPECT_EQ(error_of([] { parse_inner_resample("max", "--inner-resample"); }),
            "--inner-resample max: expected mean or dominant");
  EXPECT_EQ(error_of([] { parse_split_values("mode", "--inner-values"); }),
            "--inner-values mode: expected median or mean");
  EXPECT_EQ(error_of([] { parse_voxel_type("u32", "--type"); }),
            "--type u32: expected u8, u16, i16 or f32");
  EXPECT_EQ(error_of([] { parse_sample_type("i16", "--type"); }), "--type i16: expected u8 or u16");
  // A file's key quotes the value as the file spells it.
  EXPECT_EQ(error_of([] { parse_byte_order("Big", "job.toml:3:14: 'byte_order' ="); }),
            "job.toml:3:14: 'byte_order' = \"Big\": expected little or big");
}

// --construction threshold alone is the paper's rule at every level; an inner choice set after
// it wins, and the error construction keeps the inner levels' default.
TEST(CoreEnumNames, ConstructionChoiceSetsTheInnerLevelsForThePaperRule) {
  SplitParams p;
  p.set_choice(SplitChoice::kThreshold);
  EXPECT_EQ(p.choice, SplitChoice::kThreshold);
  EXPECT_EQ(p.inner_choice, SplitChoice::kThreshold);
  p.inner_choice = SplitChoice::kError;
  EXPECT_EQ(p.inner_choice, SplitChoice::kError);
  SplitParams q;
  q.set_choice(SplitChoice::kError);
  EXPECT_EQ(q.inner_choice, SplitParams{}.inner_choice);
}

}  // namespace
}  // namespace svx
