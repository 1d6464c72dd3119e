// Build inputs by name (pipeline/build_input.h): a synthetic scene evaluated on the fly builds
// exactly the database that the volume `svx synth` writes for it builds, for labels and
// intensities; other names go to the volume readers.

#include "pipeline/build_input.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "merge/octree_builder.h"
#include "synth/scene_volume_reader.h"
#include "synth/volume_generator.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;

uint32_t build_crc(const VolumeReader& reader, const BuildConfig& config, const fs::path& out) {
  {
    DatabaseWriter writer(out, make_database_header(reader.info(), config), true);
    build_octree(reader, config, writer);
    writer.commit();
  }
  const DatabaseStats stats = DatabaseReader(out).scan();
  EXPECT_TRUE(stats.problems.empty());
  return stats.content_crc;
}

TEST(BuildInput, SynthInputBuildsTheDatabaseOfTheGeneratedVolume) {
  const fs::path dir = svx::testing::fresh_temp_dir("build-input");
  for (const char* spec : {"synth:preset=intersecting:dims=70x52x40",
                           "synth:preset=thin-shells:dims=48:kind=intensity"}) {
    SCOPED_TRACE(spec);
    const auto procedural = open_build_input(spec);
    EXPECT_EQ(procedural->info().format, "synth");
    const auto& scene = dynamic_cast<const synth::SceneVolumeReader&>(*procedural).scene();
    synth::GenerateOptions options;
    options.sync = false;
    const synth::GenerateResult file =
        synth::generate_volume(scene, (dir / "v.nhdr").string(), options);
    const auto written = open_build_input(file.nhdr_path);
    EXPECT_EQ(written->info().format, "nrrd");
    BuildConfig config;
    config.value_kind = scene.kind;
    config.brick_size = 8;
    EXPECT_EQ(build_crc(*procedural, config, dir / "a.svxdb"),
              build_crc(*written, config, dir / "b.svxdb"));
  }
  EXPECT_THROW(open_build_input("synth:preset=sphere"), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx
