// Build job TOML files (pipeline/build_job.h).

#include "pipeline/build_job.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "test_volume.h"

namespace svx {
namespace {

// TOML cannot hold a top-level `input = "FILE"` and an `[input]` table of raw-file options
// (dims, type, …) in the same file (the table redefines the key), so the table names the file
// as `path`.
TEST(BuildJob, ARawInputWithItsLayoutFitsInOneJobFile) {
  const auto dir = svx::testing::fresh_temp_dir("build-job");
  std::ofstream(dir / "job.toml")
      << "output = \"out/v.svxdb\"\n"
         "[input]\npath = \"v.raw\"\ndims = [64, 32, 16]\ntype = \"u16\"\n";
  try {
    const BuildJob job = load_build_job(dir / "job.toml");
    EXPECT_EQ(job.input, "v.raw");
    EXPECT_EQ(job.open_options.dims, (Index3{64, 32, 16}));
  } catch (const InputError& e) {
    ADD_FAILURE() << e.what();
  }
  // Both at once is not valid TOML.
  std::ofstream(dir / "documented.toml")
      << "input = \"v.raw\"\n[input]\ndims = [64, 32, 16]\ntype = \"u16\"\n";
  EXPECT_THROW(load_build_job(dir / "documented.toml"), InputError);
  std::filesystem::remove_all(dir);
}

// The leaves' and the inner levels' overlap are separate knobs; the inner one is validated like M.
TEST(BuildJob, InnerOverlapIsItsOwnKnob) {
  const auto dir = svx::testing::fresh_temp_dir("build-job-inner");
  std::ofstream(dir / "job.toml")
      << "input = \"v.nrrd\"\n[build]\noverlap = 1\ninner_overlap = 2\n";
  const BuildJob job = load_build_job(dir / "job.toml");
  EXPECT_EQ(job.config.split.overlap, 1);
  EXPECT_EQ(job.config.inner_overlap, 2);
  EXPECT_EQ(job.config.inner_split().overlap, 2);
  EXPECT_EQ(job.config.inner_split().block_width, job.config.split.block_width);
  EXPECT_NO_THROW(job.config.validate());

  std::ofstream(dir / "default.toml") << "input = \"v.nrrd\"\n[build]\noverlap = 2\n";
  // Unset: the value kind's default, 2 for intensities and 0 for labels (docs/ACCURACY.md).
  BuildConfig unset = load_build_job(dir / "default.toml").config;
  EXPECT_FALSE(unset.inner_overlap.has_value());
  unset.value_kind = ValueKind::kIntensity;
  EXPECT_EQ(unset.inner_split().overlap, 2);
  unset.value_kind = ValueKind::kLabel;
  EXPECT_EQ(unset.inner_split().overlap, 0);

  std::ofstream(dir / "bad.toml") << "input = \"v.nrrd\"\n[build]\ninner_overlap = 3\n";
  const BuildJob bad = load_build_job(dir / "bad.toml");
  try {
    bad.config.validate();
    ADD_FAILURE() << "inner_overlap = 3 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inner_overlap = 3: expected 0, 1 or 2"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

// The construction's knobs are job keys too, named as in plan.json, parsed by the one parser of
// each enum; a misspelt key or value is an error naming the file, line and key.
TEST(BuildJob, ConstructionKeysAndTypos) {
  const auto dir = svx::testing::fresh_temp_dir("build-job-construction");
  std::ofstream(dir / "job.toml") << "input = \"v.nrrd\"\n[build]\nconstruction = \"threshold\"\n"
                                     "inner_resample = \"dominant\"\nsplit_margin = 0.25\n";
  const BuildJob job = load_build_job(dir / "job.toml");
  EXPECT_EQ(job.config.split.choice, SplitChoice::kThreshold);
  EXPECT_EQ(job.config.split.inner_choice, SplitChoice::kThreshold);
  EXPECT_EQ(job.config.split.inner_resample, InnerResample::kDominant);
  EXPECT_DOUBLE_EQ(job.config.split.split_margin, 0.25);

  auto error_of = [&](const std::string& text) -> std::string {
    std::ofstream(dir / "bad.toml") << text;
    try {
      load_build_job(dir / "bad.toml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string bad = (dir / "bad.toml").string();
  EXPECT_EQ(error_of("input = \"v.nrrd\"\n[build]\nsoler = \"exact\"\n"),
            bad +
                ":3:1: [build]: unknown key 'soler' (expected one of: kind, block_width, "
                "overlap, inner_overlap, brick_size, max_iterations, separation_threshold, "
                "min_barycentre_distance, solver, memory_limit, reconstruction, construction, "
                "inner_construction, split_margin, inner_resample, inner_side_values)");
  EXPECT_EQ(error_of("input = \"v.nrrd\"\n[build]\ninner_side_values = \"mode\"\n"),
            bad + ":3:21: 'inner_side_values' = \"mode\": expected median or mean");
  EXPECT_EQ(error_of("[input]\npath = \"v.raw\"\nbyte_order = \"bigg\"\n"),
            bad + ":3:14: 'byte_order' = \"bigg\": expected little or big");
  EXPECT_NE(error_of("inptu = \"v.nrrd\"\n").find("the job: unknown key 'inptu'"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

// Integers come from integer nodes within range: fuzz/fuzz_job_toml found `dims = [4e97, …]`
// converted to int64 (undefined behaviour) before this check.
TEST(BuildJob, IntegersAreIntegersInRange) {
  const auto dir = svx::testing::fresh_temp_dir("build-job-integers");
  auto error_of = [&](const std::string& text) -> std::string {
    std::ofstream(dir / "bad.toml") << text;
    try {
      load_build_job(dir / "bad.toml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string bad = (dir / "bad.toml").string();
  EXPECT_EQ(error_of("[input]\npath = \"v.raw\"\ndims = [4e97, 1, 1]\n"),
            bad + ":3:9: 'dims' must be an integer");
  EXPECT_EQ(error_of("[input]\npath = \"v.raw\"\ndims = [8, 0, 8]\n"),
            bad + ":3:12: 'dims' must be an integer ≥ 1, not 0");
  EXPECT_EQ(error_of("[input]\npath = \"v.raw\"\ndims = [8, 8]\n"),
            bad + ":3:8: 'dims' must be an array of 3 integers");
  EXPECT_EQ(error_of("[input]\npath = \"v.raw\"\nheader_bytes = -1\n"),
            bad + ":3:16: 'header_bytes' must be an integer ≥ 0, not -1");
  EXPECT_EQ(error_of("input = \"v.nrrd\"\n[build]\nblock_width = 1e300\n"),
            bad + ":3:15: 'block_width' must be an integer");
  EXPECT_EQ(error_of("input = \"v.nrrd\"\n[build]\nbrick_size = 4294967328\n"),
            bad +
                ":3:14: 'brick_size' must be an integer in [-2147483648, 2147483647], not "
                "4294967328");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace svx
