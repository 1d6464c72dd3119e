// Build job TOML files (pipeline/build_job.h).

#include "pipeline/build_job.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "test_volume.h"

namespace svx {
namespace {

// build_job.h documents a top-level `input = "FILE"` and an `[input]` table of raw-file options
// (dims, type, …) in the same file, but TOML cannot hold both (the table redefines the key), so
// a job file cannot describe a raw input without a sidecar. Fails today. The test uses the
// proposed fix: the table may name the file as `path`.
TEST(BuildJob, ARawInputWithItsLayoutFitsInOneJobFile) {
  const auto dir = svx::testing::fresh_temp_dir("build-job");
  std::ofstream(dir / "job.toml") << "output = \"out/v.svxdb\"\n"
                                     "[input]\npath = \"v.raw\"\ndims = [64, 32, 16]\ntype = \"u16\"\n";
  try {
    const BuildJob job = load_build_job(dir / "job.toml");
    EXPECT_EQ(job.input, "v.raw");
    EXPECT_EQ(job.open_options.dims, (Index3{64, 32, 16}));
  } catch (const InputError& e) {
    ADD_FAILURE() << e.what();
  }
  // What build_job.h documents today is not valid TOML.
  std::ofstream(dir / "documented.toml") << "input = \"v.raw\"\n[input]\ndims = [64, 32, 16]\ntype = \"u16\"\n";
  EXPECT_THROW(load_build_job(dir / "documented.toml"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace svx
