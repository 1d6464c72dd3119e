#include "io/dicom_reader.h"

#include <fmt/format.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmScanner.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "io/dense_volume_reader.h"
#include "io/natural_order.h"

namespace svx {
namespace {

namespace fs = std::filesystem;

// The DICOM Part 10 header of `file` walked before GDCM reads it: GDCM 3.0 (Debian 12's, built
// with assertions) aborts the process on some damaged file meta groups — an element whose
// length runs past the end of the file, an undefined length, a sequence — instead of failing
// (assert "Should not happen" in FileMetaInformation.cxx; found by fuzz/fuzz_dicom). Here each
// of those is an InputError naming the file, the element and its byte offset. Files without
// the "DICM" prefix are not Part 10 files: false (they are not DICOM images to svx).
bool check_file_meta(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<uint8_t> head(132 + 65536);
  in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
  const std::size_t n = std::size_t(in.gcount());
  if (n < 132 || std::memcmp(head.data() + 128, "DICM", 4) != 0) return false;
  std::error_code ec;
  const uint64_t file_bytes = fs::file_size(file, ec);
  auto u16 = [&](std::size_t at) { return uint16_t(head[at] | head[at + 1] << 8); };
  auto fail = [&](std::size_t at, uint16_t element, const std::string& what) {
    throw InputError(describe(file, fmt::format("DICOM file meta information: element "
                                                "(0002,{:04X}) at byte {}: {}",
                                                element, at, what)));
  };
  static constexpr std::array<const char*, 34> kVrs = {
      "AE", "AS", "AT", "CS", "DA", "DS", "DT", "FL", "FD", "IS", "LO", "LT",
      "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
      "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  static constexpr std::array<const char*, 13> kLongVrs = {"OB", "OD", "OF", "OL", "OV", "OW", "SQ",
                                                           "SV", "UC", "UN", "UR", "UT", "UV"};
  auto is_one_of = [](const char* vr, const auto& list) {
    return std::any_of(list.begin(), list.end(),
                       [&](const char* v) { return std::memcmp(v, vr, 2) == 0; });
  };
  std::size_t at = 132;
  while (at + 4 <= n && u16(at) == 0x0002) {
    const uint16_t element = u16(at + 2);
    if (at + 8 > n) fail(at, element, "the element header runs past the end of the file");
    const char vr[2] = {char(head[at + 4]), char(head[at + 5])};
    if (!is_one_of(vr, kVrs)) fail(at, element, "not an explicit value representation");
    const bool long_form = is_one_of(vr, kLongVrs);
    if (long_form && at + 12 > n) fail(at, element, "the element header runs past the end");
    const uint64_t length =
        long_form ? uint64_t(u16(at + 8)) | uint64_t(u16(at + 10)) << 16 : uint64_t(u16(at + 6));
    if (std::memcmp(vr, "SQ", 2) == 0) fail(at, element, "a sequence (not allowed in group 0002)");
    if (length == 0xFFFFFFFFu) fail(at, element, "undefined length (not allowed in group 0002)");
    const uint64_t value_at = at + (long_form ? 12 : 8);
    if (value_at + length > file_bytes) {
      fail(at, element,
           fmt::format("its {}-byte value runs past the end of the file ({} bytes)", length,
                       file_bytes));
    }
    if (value_at + length > n) fail(at, element, "the file meta group is over 64 KiB");
    at = std::size_t(value_at + length);
  }
  // GDCM asserts on a file that ends inside or right after its meta group (ReadCompat:
  // "is.good()"): a Part 10 file must hold a data set after it.
  if (at + 8 > file_bytes) {
    throw InputError(describe(file, fmt::format("DICOM file ends at byte {} with no data set after "
                                                "its file meta information",
                                                file_bytes)));
  }
  return true;
}

const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kSeriesDescription(0x0008, 0x103e);
const gdcm::Tag kPosition(0x0020, 0x0032);
const gdcm::Tag kOrientation(0x0020, 0x0037);
const gdcm::Tag kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kColumns(0x0028, 0x0011);
const gdcm::Tag kBitsAllocated(0x0028, 0x0100);
const gdcm::Tag kPixelRepresentation(0x0028, 0x0103);
const gdcm::Tag kSamplesPerPixel(0x0028, 0x0002);
const gdcm::Tag kSlope(0x0028, 0x1053);
const gdcm::Tag kIntercept(0x0028, 0x1052);

std::string trimmed(const char* v) {
  std::string s = v ? v : "";
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  while (!s.empty() && s.front() == ' ') s.erase(s.begin());
  return s;
}

// Backslash-separated decimal strings ("1.0\0.0\0.0").
std::vector<double> numbers(const std::string& v) {
  std::vector<double> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, '\\')) {
    try {
      out.push_back(std::stod(item));
    } catch (const std::exception&) {
      return {};
    }
  }
  return out;
}

struct DicomSlice {
  std::string file;
  double position = 0;  // along the normal
  double slope = 1, intercept = 0;
};

void check_pixel_data_length(const std::string& file, uint64_t frame_bytes);

class DicomSeriesReader final : public VolumeReader {
 public:
  DicomSeriesReader(VolumeInfo info, std::vector<DicomSlice> slices) : slices_(std::move(slices)) {
    info_ = std::move(info);
  }

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    check_box(info_, box, dst.size());
    if (box.empty()) return;
    const auto w = static_cast<std::size_t>(info_.dims.x);
    std::vector<char> buffer;
    int16_t* out = reinterpret_cast<int16_t*>(dst.data());
    for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
      const DicomSlice& slice = slices_[std::size_t(z)];
      check_pixel_data_length(slice.file, uint64_t(info_.dims.x * info_.dims.y) * 2);
      gdcm::ImageReader reader;
      reader.SetFileName(slice.file.c_str());
      if (!reader.Read()) {
        throw InputError(describe(slice.file,
                                  "GDCM cannot read the image (truncated or not "
                                  "DICOM)"));
      }
      const gdcm::Image& image = reader.GetImage();
      const gdcm::PixelFormat pf = image.GetPixelFormat();
      const std::size_t esize = pf.GetBitsAllocated() / 8;
      const std::size_t expected = w * std::size_t(info_.dims.y) * esize;
      buffer.resize(image.GetBufferLength());
      // Uncompressed pixel data: the element itself must hold the whole frame (GDCM reads a
      // file cut short without complaint).
      const gdcm::ByteValue* stored_bytes = image.GetDataElement().GetByteValue();
      const bool short_data = stored_bytes && stored_bytes->GetLength() < expected;
      if (buffer.size() < expected || short_data || !image.GetBuffer(buffer.data())) {
        throw InputError(
            describe(slice.file, fmt::format("pixel data hold {} bytes, expected {} ({}x{} of "
                                             "{} bits): truncated or undecodable",
                                             buffer.size(), expected, info_.dims.x, info_.dims.y,
                                             pf.GetBitsAllocated())));
      }
      const bool is_signed = pf.GetPixelRepresentation() == 1;
      for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
        for (int64_t x = box.lo.x; x < box.hi.x; ++x) {
          const std::size_t i = std::size_t(y) * w + std::size_t(x);
          double v;
          if (esize == 1) {
            v = is_signed ? double(int8_t(buffer[i])) : double(uint8_t(buffer[i]));
          } else {
            uint16_t raw;
            std::memcpy(&raw, buffer.data() + 2 * i, 2);  // GDCM gives host order
            v = is_signed ? double(int16_t(raw)) : double(raw);
          }
          const double hu = std::nearbyint(slice.slope * v + slice.intercept);
          *out++ = int16_t(std::clamp(hu, -32768.0, 32767.0));
        }
      }
    }
  }

 private:
  std::vector<DicomSlice> slices_;
};

// Uncompressed pixel data must lie whole in the file: GDCM reads a file cut short inside its
// pixel data without complaint (padding it). Finds the last pixel-data element header
// (7FE0,0010, little-endian, explicit or implicit VR) in the file's tail and checks that its
// declared length fits; encapsulated (compressed) data and files where no header is found are
// left to GDCM.
void check_pixel_data_length(const std::string& file, uint64_t frame_bytes) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) throw IoError(describe(file, "cannot open"));
  const uint64_t size = uint64_t(in.tellg());
  const uint64_t n = std::min<uint64_t>(size, frame_bytes + 4096);
  std::vector<unsigned char> tail(n);
  in.seekg(std::streamoff(size - n));
  in.read(reinterpret_cast<char*>(tail.data()), std::streamsize(n));
  auto u32 = [&](std::size_t i) {
    return uint32_t(tail[i]) | uint32_t(tail[i + 1]) << 8 | uint32_t(tail[i + 2]) << 16 |
           uint32_t(tail[i + 3]) << 24;
  };
  for (std::size_t i = n >= 12 ? n - 12 : 0; i-- > 0;) {
    if (tail[i] != 0xE0 || tail[i + 1] != 0x7F || tail[i + 2] != 0x10 || tail[i + 3] != 0x00) {
      continue;
    }
    const bool explicit_vr = (tail[i + 4] == 'O' && (tail[i + 5] == 'W' || tail[i + 5] == 'B'));
    const uint32_t length = explicit_vr ? u32(i + 8) : u32(i + 4);
    const std::size_t data = i + (explicit_vr ? 12 : 8);
    if (length == 0xFFFFFFFFu) return;  // encapsulated
    if (data + uint64_t(length) > n) {
      throw InputError(describe_at(file, size - n + data,
                                   fmt::format("truncated: the pixel data start here and declare "
                                               "{} bytes, the file ends after {}",
                                               length, n - data)));
    }
    return;
  }
}

}  // namespace

std::pair<std::string, std::string> split_dicom_spec(const std::string& spec) {
  std::error_code ec;
  if (fs::is_directory(spec, ec)) return {spec, ""};
  const std::size_t colon = spec.rfind(':');
  if (colon != std::string::npos && fs::is_directory(spec.substr(0, colon), ec)) {
    return {spec.substr(0, colon), spec.substr(colon + 1)};
  }
  return {spec, ""};
}

std::unique_ptr<VolumeReader> open_dicom_volume(const std::string& spec) {
  // Named variables, not a structured binding: the lambdas below capture them (clang 14, the
  // fuzz build's compiler, cannot capture structured bindings).
  const auto folder_and_uid = split_dicom_spec(spec);
  const std::string& folder = folder_and_uid.first;
  const std::string& wanted = folder_and_uid.second;
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.front() == '.' || name == "DICOMDIR" || !e.is_regular_file(ec)) {
      continue;
    }
    if (!check_file_meta(e.path().string())) continue;
    files.push_back(e.path().string());
  }
  if (ec) throw IoError(describe(folder, "cannot list the folder: " + ec.message()));
  natural_sort(files);
  gdcm::Trace::WarningOff();  // GDCM's warnings go to stderr; errors reach the user as ours
  gdcm::Scanner scanner;
  for (const gdcm::Tag& t :
       {kSeriesUid, kSeriesDescription, kPosition, kOrientation, kPixelSpacing, kRows, kColumns,
        kBitsAllocated, kPixelRepresentation, kSamplesPerPixel, kSlope, kIntercept}) {
    scanner.AddTag(t);
  }
  if (!scanner.Scan(files)) throw IoError(describe(folder, "GDCM could not scan the folder"));
  // Series -> its files (only files that are DICOM with a series UID and an image position).
  std::map<std::string, std::vector<std::string>> series;
  for (const std::string& f : files) {
    if (!scanner.IsKey(f.c_str())) continue;
    const std::string uid = trimmed(scanner.GetValue(f.c_str(), kSeriesUid));
    if (uid.empty() || !scanner.GetValue(f.c_str(), kPosition)) continue;
    series[uid].push_back(f);
  }
  if (series.empty()) {
    throw InputError(describe(folder,
                              "no DICOM image with a SeriesInstanceUID and an "
                              "ImagePositionPatient in this folder (nor TIFF slices, nor "
                              "a Zarr array)"));
  }
  auto list_series = [&] {
    std::string s;
    for (const auto& [uid, fs_] : series) {
      s += fmt::format("\n  {}:{}  ({} slices, \"{}\")", folder, uid, fs_.size(),
                       trimmed(scanner.GetValue(fs_.front().c_str(), kSeriesDescription)));
    }
    return s;
  };
  std::string uid = wanted;
  if (uid.empty()) {
    if (series.size() > 1) {
      throw InputError(describe(folder, fmt::format("{} DICOM series here: name one as "
                                                    "FOLDER:SERIES_UID:{}",
                                                    series.size(), list_series())));
    }
    uid = series.begin()->first;
  } else if (!series.count(uid)) {
    throw InputError(
        describe(folder, fmt::format("no series {} here; the series are:{}", uid, list_series())));
  }
  const std::vector<std::string>& members = series[uid];

  auto value = [&](const std::string& f, const gdcm::Tag& t) {
    return trimmed(scanner.GetValue(f.c_str(), t));
  };
  const std::string& first = members.front();
  const std::vector<double> iop = numbers(value(first, kOrientation));
  if (iop.size() != 6) {
    throw InputError(describe(first, "ImageOrientationPatient must hold 6 numbers, found '" +
                                         value(first, kOrientation) + "'"));
  }
  const std::array<double, 3> normal{iop[1] * iop[5] - iop[2] * iop[4],
                                     iop[2] * iop[3] - iop[0] * iop[5],
                                     iop[0] * iop[4] - iop[1] * iop[3]};
  const std::string rows = value(first, kRows), cols = value(first, kColumns);
  const std::string bits = value(first, kBitsAllocated), rep = value(first, kPixelRepresentation);
  const std::string spp = value(first, kSamplesPerPixel);
  if (!spp.empty() && spp != "1") {
    throw InputError(describe(first, fmt::format("{} samples per pixel, expected 1", spp)));
  }
  if (bits != "8" && bits != "16") {
    throw InputError(describe(first, fmt::format("BitsAllocated {}, expected 8 or 16", bits)));
  }
  std::vector<DicomSlice> slices;
  for (const std::string& f : members) {
    if (value(f, kRows) != rows || value(f, kColumns) != cols || value(f, kBitsAllocated) != bits ||
        value(f, kPixelRepresentation) != rep) {
      throw InputError(describe(
          f, fmt::format("slice is {}x{} with {} bits (representation {}), expected {}x{} with {} "
                         "bits (representation {}) like {}",
                         value(f, kColumns), value(f, kRows), value(f, kBitsAllocated),
                         value(f, kPixelRepresentation), cols, rows, bits, rep, first)));
    }
    const std::vector<double> o = numbers(value(f, kOrientation));
    bool same = o.size() == 6;
    for (std::size_t i = 0; same && i < 6; ++i) same = std::abs(o[i] - iop[i]) < 1e-4;
    if (!same) {
      throw InputError(
          describe(f, fmt::format("ImageOrientationPatient '{}' differs from '{}' "
                                  "of {}",
                                  value(f, kOrientation), value(first, kOrientation), first)));
    }
    const std::vector<double> p = numbers(value(f, kPosition));
    if (p.size() != 3) {
      throw InputError(describe(
          f, "ImagePositionPatient must hold 3 numbers, found '" + value(f, kPosition) + "'"));
    }
    DicomSlice s;
    s.file = f;
    s.position = p[0] * normal[0] + p[1] * normal[1] + p[2] * normal[2];
    const std::string slope = value(f, kSlope), intercept = value(f, kIntercept);
    if (!slope.empty()) s.slope = numbers(slope).empty() ? 1.0 : numbers(slope)[0];
    if (!intercept.empty()) s.intercept = numbers(intercept).empty() ? 0.0 : numbers(intercept)[0];
    slices.push_back(s);
  }
  std::sort(slices.begin(), slices.end(),
            [](const DicomSlice& a, const DicomSlice& b) { return a.position < b.position; });
  // The first gap is the series' spacing; every other must match it within 1%.
  double dz = 1.0;
  if (slices.size() > 1) {
    const double first_gap = slices[1].position - slices[0].position;
    for (std::size_t i = 1; i < slices.size(); ++i) {
      const double gap = slices[i].position - slices[i - 1].position;
      if (gap < 1e-6 || std::abs(gap - first_gap) > 0.01 * first_gap) {
        throw InputError(describe(
            slices[i].file,
            fmt::format("uneven slice spacing: {:.4g} mm from {} (slice {} along the normal), "
                        "the first gap is {:.4g} mm{}",
                        gap, slices[i - 1].file, i - 1, first_gap,
                        gap < 1e-6 ? " (two slices at one position)" : "")));
      }
    }
    dz = (slices.back().position - slices.front().position) / double(slices.size() - 1);
  }
  std::array<double, 3> spacing{1.0, 1.0, dz};
  const std::vector<double> ps = numbers(value(first, kPixelSpacing));
  if (ps.size() == 2) spacing = {ps[1], ps[0], dz};

  VolumeInfo info;
  info.path = spec;
  info.format = "dicom";
  info.dims = {std::stoll(cols.empty() ? "0" : cols), std::stoll(rows.empty() ? "0" : rows),
               int64_t(slices.size())};
  if (info.dims.x <= 0 || info.dims.y <= 0) {
    throw InputError(describe(first, "Rows / Columns missing or zero"));
  }
  info.type = VoxelType::kI16;
  info.byte_order = ByteOrder::kLittle;  // read_box returns host order
  info.spacing = spacing;
  info.compressed = false;
  for (const DicomSlice& s : slices) info.data_files.push_back(s.file);
  info.details.emplace_back("series", uid);
  const std::string description = value(first, kSeriesDescription);
  if (!description.empty()) info.details.emplace_back("desc", description);
  info.details.emplace_back(
      "slices", fmt::format("{} ({} series in the folder), normal ({:.3g}, {:.3g}, {:.3g}), "
                            "{}-bit {} stored, mapped to int16 by RescaleSlope/Intercept",
                            slices.size(), series.size(), normal[0], normal[1], normal[2], bits,
                            rep == "1" ? "signed" : "unsigned"));
  return std::make_unique<DicomSeriesReader>(std::move(info), std::move(slices));
}

}  // namespace svx
