#include "io/volume_reader.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

TEST(OpenVolume, UnknownExtensionListsTheSupportedOnes) {
  SVX_EXPECT_THROW_WITH(open_volume("/tmp/scan.vtk"), InputError, "/tmp/scan.vtk", ".raw", ".nrrd",
                        ".nii.gz", ".mhd", ".h5", ".tif");
}

TEST(OpenVolume, MissingFileIsAnIoErrorNamingIt) {
  VolumeOpenOptions options;
  options.dims = Index3{2, 2, 2};
  options.type = VoxelType::kU8;
  SVX_EXPECT_THROW_WITH(open_volume("/nonexistent/dir/v.raw", options), IoError,
                        "/nonexistent/dir/v.raw");
  SVX_EXPECT_THROW_WITH(open_volume("/nonexistent/dir/v.nii.gz"), IoError,
                        "/nonexistent/dir/v.nii.gz");
}

TEST(OpenVolume, ExtensionsAreCaseInsensitive) {
  test::TempDir dir;
  const std::string path = dir.file("UPPER.NRRD");
  test::write_file(path, test::concat(test::to_bytes("NRRD0004\ntype: uint8\ndimension: 3\n"
                                                     "sizes: 2 2 2\nencoding: raw\n\n"),
                                      test::Bytes(8, std::byte{3})));
  EXPECT_EQ(open_volume(path)->info().format, "nrrd");
}

}  // namespace
}  // namespace svx
