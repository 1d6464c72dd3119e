#include "io/dicom_reader.h"

#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageWriter.h>
#include <gdcmUIDGenerator.h>
#include <gdcmUIDs.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

constexpr int kW = 23, kH = 17;

// Stored value of voxel (x, y) of slice k (k = index along the normal).
int16_t stored(int x, int y, int k) {
  return int16_t(x * 13 - y * 7 + k * 101 - 200);
}

struct Series {
  std::string uid;
  double dz = 2.5;
  double slope = 1.0, intercept = -1024.0;
  std::array<double, 6> iop{1, 0, 0, 0, 1, 0};
  int width = kW;
};

// Writes slice k of a series with GDCM: a CT image at position origin + k·dz·normal.
void write_slice(const std::string& path, const Series& s, int k, double position) {
  gdcm::ImageWriter w;
  gdcm::Image& im = w.GetImage();
  im.SetNumberOfDimensions(2);
  const unsigned int dims[2] = {unsigned(s.width), unsigned(kH)};
  im.SetDimensions(dims);
  im.SetPixelFormat(gdcm::PixelFormat::INT16);
  im.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  im.SetSpacing(0, 0.75);  // between columns
  im.SetSpacing(1, 0.5);   // between rows
  const std::array<double, 3> n{s.iop[1] * s.iop[5] - s.iop[2] * s.iop[4],
                                s.iop[2] * s.iop[3] - s.iop[0] * s.iop[5],
                                s.iop[0] * s.iop[4] - s.iop[1] * s.iop[3]};
  const double origin[3] = {10.0 + position * n[0], -4.0 + position * n[1], 30.0 + position * n[2]};
  im.SetOrigin(origin);
  im.SetOrigin(2, origin[2]);  // SetOrigin(double[3]) keeps only NumberOfDimensions components
  im.SetDirectionCosines(s.iop.data());
  im.SetSlope(s.slope);
  im.SetIntercept(s.intercept);
  std::vector<int16_t> pixels(std::size_t(s.width) * kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < s.width; ++x) pixels[std::size_t(y * s.width + x)] = stored(x, y, k);
  gdcm::DataElement pd(gdcm::Tag(0x7fe0, 0x0010));
  pd.SetByteValue(reinterpret_cast<const char*>(pixels.data()), uint32_t(pixels.size() * 2));
  im.SetDataElement(pd);
  gdcm::DataSet& ds = w.GetFile().GetDataSet();
  gdcm::DataElement sop(gdcm::Tag(0x0008, 0x0016));
  const char* ct = gdcm::UIDs::GetUIDString(gdcm::UIDs::CTImageStorage);
  sop.SetByteValue(ct, uint32_t(std::strlen(ct)));
  ds.Replace(sop);
  gdcm::Attribute<0x0020, 0x000e> series;
  series.SetValue(s.uid);
  ds.Replace(series.GetAsDataElement());
  // The geometry and the rescale as attributes too (ImageWriter also derives them from im).
  gdcm::Attribute<0x0020, 0x0032> ipp;
  ipp.SetValues(origin, 3);
  ds.Replace(ipp.GetAsDataElement());
  gdcm::Attribute<0x0020, 0x0037> iop;
  iop.SetValues(s.iop.data(), 6);
  ds.Replace(iop.GetAsDataElement());
  gdcm::Attribute<0x0028, 0x0030> spacing;
  const double ps[2] = {0.5, 0.75};  // rows, columns
  spacing.SetValues(ps, 2);
  ds.Replace(spacing.GetAsDataElement());
  gdcm::Attribute<0x0028, 0x1053> slope;
  slope.SetValue(s.slope);
  ds.Replace(slope.GetAsDataElement());
  gdcm::Attribute<0x0028, 0x1052> intercept;
  intercept.SetValue(s.intercept);
  ds.Replace(intercept.GetAsDataElement());
  gdcm::Attribute<0x0008, 0x103e> desc;
  desc.SetValue("svx test");
  ds.Replace(desc.GetAsDataElement());
  gdcm::Attribute<0x0020, 0x0013> instance;
  instance.SetValue(k + 1);
  ds.Replace(instance.GetAsDataElement());
  w.SetFileName(path.c_str());
  ASSERT_TRUE(w.Write()) << path;
}

// Slices 0..n-1 written in a shuffled file order under names that do not sort by position.
void write_series(const std::string& dir, const Series& s, int n,
                  const std::string& prefix = "im") {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    const int k = (i * 5 + 2) % n;  // a permutation for n coprime to 5
    write_slice(dir + "/" + prefix + std::to_string(i), s, k, k * s.dz);
  }
}

Bytes expected_hu(const Series& s, int n, int width = kW) {
  Bytes out;
  for (int k = 0; k < n; ++k)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < width; ++x) {
        const int16_t v = int16_t(std::lround(s.slope * stored(x, y, k) + s.intercept));
        const auto* b = reinterpret_cast<const std::byte*>(&v);
        out.insert(out.end(), b, b + 2);
      }
  return out;
}

TEST(DicomReader, OutOfOrderSliceReadInPositionOrderWithHounsfieldUnits) {
  test::TempDir dir;
  Series s;
  s.uid = "1.2.826.0.1.3680043.2.1125.1.1";
  s.slope = 2.0;
  s.intercept = -1024.0;
  write_series(dir.file("ct"), s, 7);
  const auto r = open_volume(dir.file("ct"));
  EXPECT_EQ(r->info().format, "dicom");
  EXPECT_EQ(r->info().dims, (Index3{kW, kH, 7}));
  EXPECT_EQ(r->info().type, VoxelType::kI16);
  EXPECT_NEAR(r->info().spacing[0], 0.75, 1e-9);
  EXPECT_NEAR(r->info().spacing[1], 0.5, 1e-9);
  EXPECT_NEAR(r->info().spacing[2], 2.5, 1e-6);
  ASSERT_FALSE(r->info().details.empty());
  EXPECT_EQ(r->info().details[0].second, s.uid);
  test::expect_reads_match(*r, expected_hu(s, 7));
}

TEST(DicomReader, NegativeSliceSpacingAndObliqueNormal) {
  test::TempDir dir;
  Series s;
  s.uid = "1.2.3.4.5";
  s.dz = -1.25;  // positions decrease as k grows: k = 0 is the far end along the normal
  const double c = std::cos(0.3), si = std::sin(0.3);
  s.iop = {c, si, 0, -si, c, 0};
  write_series(dir.file("ct"), s, 6);
  const auto r = open_volume(dir.file("ct"));
  EXPECT_NEAR(r->info().spacing[2], 1.25, 1e-4);
  // Along the normal the order is k = 5, 4, ..., 0.
  const Bytes hu = expected_hu(s, 6);
  const std::size_t plane = std::size_t(kW) * kH * 2;
  for (int z = 0; z < 6; ++z) {
    const Bytes got = test::read_box(*r, {{0, 0, z}, {kW, kH, z + 1}});
    const Bytes want(hu.begin() + std::ptrdiff_t((5 - z) * plane),
                     hu.begin() + std::ptrdiff_t((6 - z) * plane));
    EXPECT_EQ(got, want) << "z " << z;
  }
}

TEST(DicomReader, OneSliceAndSeveralSeries) {
  test::TempDir dir;
  Series a, b;
  a.uid = "1.2.3.100";
  b.uid = "1.2.3.200";
  write_series(dir.file("two"), a, 1, "a");
  write_series(dir.file("two"), b, 3, "b");
  test::write_file(dir.file("two/README.txt"), std::string("not a DICOM file"));
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("two")), InputError, "2 DICOM series", "1.2.3.100",
                        "1.2.3.200", "(1 slices", "(3 slices");
  const auto one = open_volume(dir.file("two") + ":1.2.3.100");
  EXPECT_EQ(one->info().dims, (Index3{kW, kH, 1}));
  test::expect_reads_match(*one, expected_hu(a, 1));
  EXPECT_EQ(open_volume(dir.file("two") + ":1.2.3.200")->info().dims.z, 3);
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("two") + ":9.9"), InputError, "no series 9.9",
                        "1.2.3.100");
}

TEST(DicomReader, UnevenSpacingDifferentSizeAndTruncationAreErrors) {
  {
    test::TempDir dir;
    Series s;
    s.uid = "1.5";
    write_series(dir.file("ct"), s, 4);
    write_slice(dir.file("ct/extra"), s, 4, 4 * s.dz + 1.0);  // a gap of 3.5 instead of 2.5
    SVX_EXPECT_THROW_WITH(open_volume(dir.file("ct")), InputError, "uneven slice spacing", "extra");
  }
  {
    test::TempDir dir;
    Series s;
    s.uid = "1.6";
    write_series(dir.file("ct"), s, 3);
    Series wide = s;
    wide.width = kW + 1;
    write_slice(dir.file("ct/wide"), wide, 3, 3 * s.dz);
    SVX_EXPECT_THROW_WITH(open_volume(dir.file("ct")), InputError, "wide", "24x17", "23x17");
  }
  {
    test::TempDir dir;
    Series s;
    s.uid = "1.7";
    write_series(dir.file("ct"), s, 3);
    Bytes bytes = test::read_file(dir.file("ct/im1"));
    bytes.resize(bytes.size() - 300);  // cut into the pixel data
    test::write_file(dir.file("ct/im1"), bytes);
    const auto r = open_volume(dir.file("ct"));
    SVX_EXPECT_THROW_WITH(test::read_box(*r, {{0, 0, 0}, {kW, kH, 3}}), InputError, "im1",
                          "truncated");
  }
  {
    // A file meta element whose length runs past the end of the file: GDCM 3.0 aborted the
    // process on it (an assertion; fuzz/fuzz_dicom's first finding); now an error naming the
    // file, the element and its offset.
    test::TempDir dir;
    Series s;
    s.uid = "1.8";
    write_series(dir.file("ct"), s, 2);
    Bytes bytes = test::read_file(dir.file("ct/im0"));
    const std::string ts_header("\x02\x00\x10\x00UI", 6);
    const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const std::size_t at = text.find(ts_header);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 6] = std::byte{0xF0};
    bytes[at + 7] = std::byte{0xFF};
    test::write_file(dir.file("ct/im0"), bytes);
    SVX_EXPECT_THROW_WITH(open_volume(dir.file("ct")), InputError, "im0", "(0002,0010)",
                          "runs past the end of the file");
  }
  {
    // A file that ends right after its meta group (GDCM asserted "is.good()").
    test::TempDir dir;
    Series s;
    s.uid = "1.9";
    write_series(dir.file("ct"), s, 2);
    Bytes bytes = test::read_file(dir.file("ct/im1"));
    // (0002,0000) UL at byte 132 holds the meta group's length after that element.
    uint32_t group_length = 0;
    std::memcpy(&group_length, bytes.data() + 140, 4);
    bytes.resize(144 + group_length);
    test::write_file(dir.file("ct/im1"), bytes);
    SVX_EXPECT_THROW_WITH(open_volume(dir.file("ct")), InputError, "im1", "no data set");
  }
  test::TempDir empty;
  fs::create_directories(empty.file("none"));
  SVX_EXPECT_THROW_WITH(open_volume(empty.file("none")), InputError, "no DICOM image");
}

}  // namespace
}  // namespace svx
