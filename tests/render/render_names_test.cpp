// One parser per enum (core/enum_names.h): every accepted spelling, the canonical name printed,
// and an error that names the flag and lists the accepted names.

#include "render/render_names.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"
#include "core/voxel_type.h"
#include "db/database_header.h"
#include "tests/support/error_of.h"

namespace {

using svx::testing::error_of;

using svx::InputError;
using svx::Reconstruction;
using svx::ValueKind;
using svx::render::Mode;

TEST(EnumNames, ValueKind) {
  EXPECT_EQ(svx::parse_value_kind("label", "--kind"), ValueKind::kLabel);
  EXPECT_EQ(svx::parse_value_kind("labels", "--kind"), ValueKind::kLabel);
  EXPECT_EQ(svx::parse_value_kind("intensity", "--kind"), ValueKind::kIntensity);
  EXPECT_EQ(svx::parse_value_kind("intensities", "--kind"), ValueKind::kIntensity);
  EXPECT_EQ(svx::parse_value_kind_or_auto("auto", "--kind"), std::nullopt);
  EXPECT_EQ(svx::parse_value_kind_or_auto("", "--kind"), std::nullopt);
  EXPECT_EQ(svx::parse_value_kind_or_auto("label", "--kind"), ValueKind::kLabel);
  EXPECT_EQ(error_of([] { svx::parse_value_kind("auto", "--kind"); }),
            "--kind auto: expected label or intensity");
  EXPECT_EQ(error_of([] { svx::parse_value_kind_or_auto("labels2", "--kind"); }),
            "--kind labels2: expected label, intensity or auto");
}

TEST(EnumNames, ReconstructionAcceptsBothLinearSpellings) {
  EXPECT_EQ(svx::parse_reconstruction("split", "--reconstruction"), Reconstruction::kSplit);
  EXPECT_EQ(svx::parse_reconstruction("nearest", "--reconstruction"), Reconstruction::kNearest);
  EXPECT_EQ(svx::parse_reconstruction("linear", "--reconstruction"), Reconstruction::kLinear);
  EXPECT_EQ(svx::parse_reconstruction("trilinear", "--reconstruction"), Reconstruction::kLinear);
  EXPECT_EQ(svx::reconstruction_name(Reconstruction::kLinear), "linear");
  EXPECT_EQ(svx::reconstruction_name(Reconstruction(7)), "unknown");
  EXPECT_EQ(error_of([] { svx::parse_reconstruction("cubic", "--recon"); }),
            "--recon cubic: expected split, nearest or linear (or trilinear)");
}

TEST(EnumNames, ModeAcceptsBothLinearSpellings) {
  using svx::render::parse_mode;
  EXPECT_EQ(parse_mode("split", "m"), Mode::kSplit);
  EXPECT_EQ(parse_mode("nearest", "m"), Mode::kNearest);
  EXPECT_EQ(parse_mode("trilinear", "m"), Mode::kTrilinear);
  EXPECT_EQ(parse_mode("linear", "m"), Mode::kTrilinear);
  EXPECT_STREQ(svx::render::mode_name(Mode::kTrilinear), "trilinear");
  EXPECT_EQ(svx::render::parse_mode_or_auto("auto", "m"), std::nullopt);
  EXPECT_EQ(svx::render::parse_mode_or_auto("", "m"), std::nullopt);
  EXPECT_EQ(svx::render::parse_mode_or_auto("linear", "m"), Mode::kTrilinear);
  EXPECT_EQ(error_of([] { svx::render::parse_mode_or_auto("cubic", "--reconstruction"); }),
            "--reconstruction cubic: expected auto, split, nearest or trilinear (or linear)");
  // The database's reconstruction and the render mode that draws it.
  for (const char* name : {"split", "nearest", "linear", "trilinear"})
    EXPECT_EQ(svx::render::mode_for(svx::parse_reconstruction(name, "r")), parse_mode(name, "m"))
        << name;
}

TEST(EnumNames, BackendAndEffects) {
  EXPECT_EQ(svx::render::parse_backend("cpu", "--backend"), svx::render::BackendKind::kCpu);
  EXPECT_EQ(svx::render::parse_backend("cuda", "--backend"), svx::render::BackendKind::kCuda);
  EXPECT_EQ(error_of([] { svx::render::parse_backend("gpu", "--backend"); }),
            "--backend gpu: expected cpu or cuda");
  const uint32_t bits = svx::render::parse_effects("shading,fog");
  EXPECT_EQ(svx::render::effects_name(bits), "shading,fog");
  EXPECT_EQ(svx::render::parse_effects("none"), 0u);
  EXPECT_EQ(svx::render::effects_name(0), "none");
  EXPECT_NE(error_of([] { svx::render::parse_effects("glow"); }).find("unknown effect 'glow'"),
            std::string::npos);
}

}  // namespace
