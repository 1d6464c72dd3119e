#include "io/tiff_reader.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <glob.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/durable_file.h"
#include "core/error.h"
#include "io/byte_order.h"
#include "io/dense_volume_reader.h"
#include "io/header_text.h"
#include "io/natural_order.h"

namespace svx {
namespace {

// The largest tile the reader decodes (tiles are decoded one at a time into a buffer this size).
constexpr uint64_t kMaxTileBytes = uint64_t(256) << 20;
// A compressed strip is decoded whole: room for a 16384² 32-bit float slice in one strip.
constexpr uint64_t kMaxStripBytes = uint64_t(1) << 30;

namespace fs = std::filesystem;

// Largest covering span of uncompressed rows read at once (as the dense reader does).
constexpr uint64_t kMaxSpanBytes = 4ull << 20;

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_tiff_name(const std::string& name) {
  const std::string n = header_text::lower(name);
  return ends_with(n, ".tif") || ends_with(n, ".tiff") || ends_with(n, ".btf");
}

// A libtiff handle whose errors are collected into a message instead of printed on stderr.
class TiffHandle {
 public:
  explicit TiffHandle(const std::string& path) : path_(path) {
    TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetErrorHandlerExtR(opts, &TiffHandle::on_error, this);
    TIFFOpenOptionsSetWarningHandlerExtR(opts, &TiffHandle::on_warning, this);
    // "m": no mmap of the whole file for every open. Not "O" (strip and tile offsets loaded on
    // demand): libtiff 4.5 (Debian 12's, built with assertions) aborts in that path when the
    // file's offset array is shorter than the strip count (_TIFFFetchStrileValue: "strile <
    // nStripArrayAllocNew"; found by fuzz/fuzz_tiff); loaded at open, the arrays cost 16 bytes
    // per strip or tile and such a file is an error.
    tif_ = TIFFOpenExt(path.c_str(), "rm", opts);
    TIFFOpenOptionsFree(opts);
    if (!tif_) {
      if (::access(path.c_str(), R_OK) != 0) {
        throw IoError(describe_errno(path, "cannot open", errno));
      }
      throw InputError(describe(path, "cannot open as TIFF: " + take_error()));
    }
  }
  ~TiffHandle() {
    if (tif_) TIFFClose(tif_);
  }
  TiffHandle(const TiffHandle&) = delete;
  TiffHandle& operator=(const TiffHandle&) = delete;

  TIFF* get() const { return tif_; }
  const std::string& path() const { return path_; }
  std::string take_error() {
    std::string e = error_.empty() ? std::string("libtiff reported no reason") : error_;
    error_.clear();
    return e;
  }

 private:
  static int on_error(TIFF*, void* user, const char* module, const char* format, va_list ap) {
    auto* self = static_cast<TiffHandle*>(user);
    char buf[512];
    std::vsnprintf(buf, sizeof buf, format, ap);
    if (!self->error_.empty()) self->error_ += "; ";
    if (module && *module) self->error_ += std::string(module) + ": ";
    self->error_ += buf;
    return 1;  // handled: nothing printed
  }
  static int on_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

  std::string path_;
  std::string error_;
  TIFF* tif_ = nullptr;
};

// What a slice's directory says about its pixels and their layout.
struct SliceLayout {
  uint32_t width = 0, height = 0;
  VoxelType type = VoxelType::kU8;
  bool tiled = false;
  uint32_t rows_per_strip = 0;  // strips
  uint32_t tile_width = 0, tile_height = 0;
  uint16_t compression = COMPRESSION_NONE;
  uint16_t fill_order = FILLORDER_MSB2LSB;
};

struct Slice {
  uint32_t file = 0;        // index into the file list
  uint32_t page = 0;        // directory number in that file
  uint64_t dir_offset = 0;  // byte offset of the directory, for TIFFSetSubDirectory
  SliceLayout layout;
  // Uncompressed strips (at most kMaxKeptStrips): offset and byte count of each, so read_box
  // needs only pread on the file, not libtiff's parse of the directory.
  std::vector<uint64_t> strips;
  bool big_endian = false;
};

constexpr uint32_t kMaxKeptStrips = 4096;

bool raw_strips(const SliceLayout& l) {
  return !l.tiled && l.compression == COMPRESSION_NONE && l.fill_order == FILLORDER_MSB2LSB;
}

std::string compression_name(uint16_t c) {
  if (c == COMPRESSION_NONE) return "uncompressed";
  if (const TIFFCodec* codec = TIFFFindCODEC(c)) return codec->name;
  return fmt::format("compression {}", c);
}

std::string slice_name(const std::vector<std::string>& files, const Slice& s, bool multi_page) {
  return multi_page ? fmt::format("{} page {}", files[s.file], s.page) : files[s.file];
}

// Reads the current directory's layout; throws InputError naming the file and page for what
// svx cannot read.
SliceLayout read_layout(TiffHandle& h, uint32_t page) {
  TIFF* tif = h.get();
  auto fail = [&](const std::string& what) {
    throw InputError(describe(h.path(), fmt::format("page {}: {}", page, what)));
  };
  SliceLayout l;
  uint16_t bits = 1, format = SAMPLEFORMAT_UINT, spp = 1;
  uint32_t depth = 1;
  if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &l.width) ||
      !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &l.height)) {
    fail("no ImageWidth / ImageLength");
  }
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_IMAGEDEPTH, &depth);
  TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &l.compression);
  TIFFGetFieldDefaulted(tif, TIFFTAG_FILLORDER, &l.fill_order);
  if (l.width == 0 || l.height == 0) fail(fmt::format("image is {}x{}", l.width, l.height));
  if (spp != 1) fail(fmt::format("{} samples per pixel, expected 1 (grey-level slices)", spp));
  if (depth != 1) fail(fmt::format("ImageDepth {}, expected 2-D slices", depth));
  if (bits == 8 && format == SAMPLEFORMAT_UINT) {
    l.type = VoxelType::kU8;
  } else if (bits == 16 && format == SAMPLEFORMAT_UINT) {
    l.type = VoxelType::kU16;
  } else if (bits == 16 && format == SAMPLEFORMAT_INT) {
    l.type = VoxelType::kI16;
  } else if (bits == 32 && format == SAMPLEFORMAT_IEEEFP) {
    l.type = VoxelType::kF32;
  } else {
    const char* f = format == SAMPLEFORMAT_INT      ? "signed"
                    : format == SAMPLEFORMAT_IEEEFP ? "float"
                                                    : "unsigned";
    fail(
        fmt::format("{}-bit {} samples are not supported (supported: 8-bit unsigned, 16-bit "
                    "unsigned or signed, 32-bit float)",
                    bits, f));
  }
  if (!TIFFIsCODECConfigured(l.compression)) {
    fail(fmt::format("{} is not available in this libtiff", compression_name(l.compression)));
  }
  l.tiled = TIFFIsTiled(tif) != 0;
  if (l.tiled) {
    TIFFGetField(tif, TIFFTAG_TILEWIDTH, &l.tile_width);
    TIFFGetField(tif, TIFFTAG_TILELENGTH, &l.tile_height);
    if (l.tile_width == 0 || l.tile_height == 0) fail("tiles of size 0");
    // One tile is decoded into memory at a time: a tile the header makes huge (65536 × 65536
    // in a file of a few KiB asked for a 64 GiB buffer; found by fuzz/fuzz_tiff) is refused.
    const uint64_t tile_bytes = uint64_t(l.tile_width) * l.tile_height * voxel_type_size(l.type);
    if (tile_bytes > kMaxTileBytes) {
      fail(fmt::format("tiles of {}x{} ({} bytes) are over the {} MiB a tile may hold",
                       l.tile_width, l.tile_height, tile_bytes, kMaxTileBytes >> 20));
    }
  } else {
    TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &l.rows_per_strip);
    l.rows_per_strip = std::clamp<uint32_t>(l.rows_per_strip, 1, l.height);
    // A compressed strip is decoded into memory whole (uncompressed ones are read in place):
    // a bound like a tile's (a 2 TB strip from a header of a few bytes: fuzz/fuzz_tiff).
    const uint64_t strip_bytes = uint64_t(l.rows_per_strip) * l.width * voxel_type_size(l.type);
    if (!raw_strips(l) && strip_bytes > kMaxStripBytes) {
      fail(
          fmt::format("{} strips of {} rows of {} pixels ({} bytes) are over the {} MiB a "
                      "compressed strip may hold (rewrite with fewer rows per strip, e.g. "
                      "tiffcp -r 64)",
                      compression_name(l.compression), l.rows_per_strip, l.width, strip_bytes,
                      kMaxStripBytes >> 20));
    }
  }
  // A file cut short usually loses its last strip or tile: check it now, so the error comes
  // before the build rather than hours into it.
  const uint32_t striles = TIFFNumberOfStrips(tif);
  if (striles == 0) fail("no strips or tiles");
  struct stat st {};
  if (fstat(TIFFFileno(tif), &st) == 0) {
    const uint64_t end =
        TIFFGetStrileOffset(tif, striles - 1) + TIFFGetStrileByteCount(tif, striles - 1);
    if (end > static_cast<uint64_t>(st.st_size)) {
      fail(fmt::format("truncated: its last {} ends at byte {}, the file has {} bytes",
                       l.tiled ? "tile" : "strip", end, st.st_size));
    }
    // Uncompressed pixels take their bytes in the file: a header claiming more (a 305-byte file
    // whose strips all pointed at the same few bytes read as 2 × 2 162 824 pixels; found by
    // fuzz/fuzz_tiff) is refused.
    const uint64_t pixel_bytes = uint64_t(l.width) * l.height * voxel_type_size(l.type);
    if (l.compression == COMPRESSION_NONE && pixel_bytes > static_cast<uint64_t>(st.st_size)) {
      fail(fmt::format("{}x{} uncompressed pixels need {} bytes, the file has {}", l.width,
                       l.height, pixel_bytes, st.st_size));
    }
  }
  return l;
}

std::vector<std::string> list_file_names(const std::string& list_path) {
  std::ifstream in(list_path);
  if (!in) throw InputError(describe(list_path, "cannot open the slice list"));
  std::vector<std::string> files;
  std::string line;
  while (std::getline(in, line)) {
    const std::string_view t = header_text::trim(line);
    if (t.empty() || t.front() == '#') continue;
    files.push_back(header_text::relative_to_header(list_path, t));
  }
  if (files.empty()) throw InputError(describe(list_path, "the slice list names no file"));
  return files;
}

std::vector<std::string> slice_files(const std::string& spec) {
  std::error_code ec;
  if (fs::is_directory(spec, ec)) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(spec, ec)) {
      const std::string name = e.path().filename().string();
      if (name.empty() || name.front() == '.' || !is_tiff_name(name)) continue;
      if (!e.is_regular_file(ec)) continue;
      names.push_back(name);
    }
    if (names.empty()) throw InputError(describe(spec, "the folder holds no .tif / .tiff file"));
    natural_sort(names);
    for (std::string& n : names) n = (fs::path(spec) / n).string();
    return names;
  }
  if (spec.find_first_of("*?[") != std::string::npos) {
    glob_t g{};
    const int rc = ::glob(spec.c_str(), GLOB_NOSORT, nullptr, &g);
    std::vector<std::string> names;
    for (std::size_t i = 0; rc == 0 && i < g.gl_pathc; ++i) names.emplace_back(g.gl_pathv[i]);
    globfree(&g);
    if (names.empty()) throw InputError(describe(spec, "no file matches the pattern"));
    natural_sort(names);
    return names;
  }
  const std::string lower = header_text::lower(spec);
  if (ends_with(lower, ".txt") || ends_with(lower, ".lst")) return list_file_names(spec);
  return {spec};
}

void pread_exact(int fd, const std::string& path, uint64_t offset, std::span<std::byte> dst) {
  std::size_t done = 0;
  if (const int err = read_all_at(fd, dst, offset, done))
    throw IoError(describe_errno(path, fmt::format("read at byte {}", offset + done), err));
  if (done < dst.size()) {
    throw InputError(
        describe_at(path, offset + done,
                    fmt::format("file ends inside the image data ({} more bytes expected)",
                                dst.size() - done)));
  }
}

// A plain file descriptor for the uncompressed fast path, closed when replaced or destroyed.
struct FileDescriptor {
  int fd = -1;
  uint32_t file = std::numeric_limits<uint32_t>::max();
  FileDescriptor() = default;
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
  void open(const std::string& path, uint32_t index) {
    if (fd >= 0) ::close(fd);
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    file = index;
    if (fd < 0) throw IoError(describe_errno(path, "cannot open", errno));
  }
};

class TiffStackReader final : public VolumeReader {
 public:
  TiffStackReader(VolumeInfo info, std::vector<std::string> files, std::vector<Slice> slices)
      : files_(std::move(files)), slices_(std::move(slices)) {
    info_ = std::move(info);
  }

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    check_box(info_, box, dst.size());
    if (box.empty()) return;
    const Index3 s = box.size();
    const std::size_t plane = static_cast<std::size_t>(s.x * s.y) * voxel_type_size(info_.type);
    // The slices side by side: a compressed stack's read is its decoding (docs/INPUTS.md), and
    // slices decode independently. Each task opens its own files; an error in any slice is the
    // read's error (TBB rethrows it here).
    tbb::parallel_for(tbb::blocked_range<int64_t>(box.lo.z, box.hi.z),
                      [&](const tbb::blocked_range<int64_t>& zs) {
                        read_planes(box, zs.begin(), zs.end(), dst, plane);
                      });
  }

 private:
  // Planes [z0, z1) of `box` into their place in dst (`plane` bytes each).
  void read_planes(const Box3& box, int64_t z0, int64_t z1, std::span<std::byte> dst,
                   std::size_t plane) const {
    std::unique_ptr<TiffHandle> handle;
    uint32_t open_file = std::numeric_limits<uint32_t>::max();
    uint32_t page = 0;
    std::vector<std::byte> scratch;
    FileDescriptor fd;
    for (int64_t z = z0; z < z1; ++z) {
      const Slice& slice = slices_[static_cast<std::size_t>(z)];
      const std::span<std::byte> out =
          dst.subspan(static_cast<std::size_t>(z - box.lo.z) * plane, plane);
      if (!slice.strips.empty()) {
        const std::string& path = files_[slice.file];
        if (fd.file != slice.file) fd.open(path, slice.file);
        read_raw_strips(
            fd.fd, path, slice, box,
            [&](uint32_t i) {
              return std::pair{slice.strips[2 * i], slice.strips[2 * i + 1]};
            },
            out, scratch);
        continue;
      }
      if (slice.file != open_file) {
        handle = std::make_unique<TiffHandle>(files_[slice.file]);
        open_file = slice.file;
        page = 0;
      }
      if (slice.page != page) {
        if (!TIFFSetSubDirectory(handle->get(), slice.dir_offset)) {
          throw InputError(describe(handle->path(),
                                    fmt::format("page {}: {}", slice.page, handle->take_error())));
        }
        page = slice.page;
      }
      read_slice(*handle, slice, box, out, scratch);
    }
  }

  [[noreturn]] void decode_error(TiffHandle& h, const Slice& slice, const char* what,
                                 uint32_t index) const {
    throw InputError(describe(h.path(), fmt::format("page {}: cannot decode {} {}: {}", slice.page,
                                                    what, index, h.take_error())));
  }

  void read_slice(TiffHandle& h, const Slice& slice, const Box3& box, std::span<std::byte> out,
                  std::vector<std::byte>& scratch) const {
    const SliceLayout& l = slice.layout;
    TIFF* tif = h.get();
    const std::size_t esize = voxel_type_size(info_.type);
    const auto x0 = static_cast<uint32_t>(box.lo.x), x1 = static_cast<uint32_t>(box.hi.x);
    const auto y0 = static_cast<uint32_t>(box.lo.y), y1 = static_cast<uint32_t>(box.hi.y);
    const std::size_t row_bytes = (x1 - x0) * esize;
    const std::size_t scanline = std::size_t(l.width) * esize;

    if (l.tiled) {
      const std::size_t tile_row = std::size_t(l.tile_width) * esize;
      scratch.resize(static_cast<std::size_t>(TIFFTileSize(tif)));
      for (uint32_t ty = y0 / l.tile_height * l.tile_height; ty < y1; ty += l.tile_height) {
        for (uint32_t tx = x0 / l.tile_width * l.tile_width; tx < x1; tx += l.tile_width) {
          const uint32_t tile = TIFFComputeTile(tif, tx, ty, 0, 0);
          if (TIFFReadEncodedTile(tif, tile, scratch.data(),
                                  static_cast<tmsize_t>(scratch.size())) < 0) {
            decode_error(h, slice, "tile", tile);
          }
          const uint32_t cx0 = std::max(x0, tx), cx1 = std::min(x1, tx + l.tile_width);
          const uint32_t cy0 = std::max(y0, ty), cy1 = std::min(y1, ty + l.tile_height);
          for (uint32_t y = cy0; y < cy1; ++y) {
            std::memcpy(out.data() + (y - y0) * row_bytes + (cx0 - x0) * esize,
                        scratch.data() + (y - ty) * tile_row + (cx0 - tx) * esize,
                        (cx1 - cx0) * esize);
          }
        }
      }
      return;
    }

    if (raw_strips(l)) {
      read_raw_strips(
          TIFFFileno(tif), h.path(), slice, box,
          [&](uint32_t i) {
            return std::pair{TIFFGetStrileOffset(tif, i), TIFFGetStrileByteCount(tif, i)};
          },
          out, scratch);
      return;
    }
    const uint32_t rps = l.rows_per_strip;
    for (uint32_t strip = y0 / rps; strip * rps < y1; ++strip) {
      const uint32_t sy0 = strip * rps;
      const uint32_t cy0 = std::max(y0, sy0), cy1 = std::min(y1, sy0 + rps);
      const uint32_t rows = std::min(rps, l.height - sy0);
      scratch.resize(rows * scanline);
      const tmsize_t got =
          TIFFReadEncodedStrip(tif, strip, scratch.data(), static_cast<tmsize_t>(scratch.size()));
      if (got < static_cast<tmsize_t>(scratch.size())) decode_error(h, slice, "strip", strip);
      for (uint32_t y = cy0; y < cy1; ++y) {
        std::memcpy(out.data() + (y - y0) * row_bytes,
                    scratch.data() + (y - sy0) * scanline + x0 * esize, row_bytes);
      }
    }
  }

  // Uncompressed strips: read only the box's bytes with pread, as the raw reader would.
  // strip(i) gives strip i's offset and byte count. Strips that lie back to back in the file —
  // libtiff chops one large uncompressed strip into strips of about 8 KiB, and scanners write
  // one-row strips — are read as one run: one pread for full-width rows, one covering span of at
  // most kMaxSpanBytes otherwise (64 preads a 512 × 512 u16 slice took 5× the raw reader's time
  // for the same bytes).
  template <typename StripAt>
  void read_raw_strips(int fd, const std::string& path, const Slice& slice, const Box3& box,
                       StripAt strip_at, std::span<std::byte> out,
                       std::vector<std::byte>& scratch) const {
    const SliceLayout& l = slice.layout;
    const std::size_t esize = voxel_type_size(info_.type);
    const auto x0 = static_cast<uint32_t>(box.lo.x), x1 = static_cast<uint32_t>(box.hi.x);
    const auto y0 = static_cast<uint32_t>(box.lo.y), y1 = static_cast<uint32_t>(box.hi.y);
    const std::size_t row_bytes = (x1 - x0) * esize;
    const std::size_t scanline = std::size_t(l.width) * esize;
    const bool full_rows = row_bytes == scanline;
    // Rows [run_y0, run_y1) whose needed bytes start at file offset run_first, one scanline apart.
    uint64_t run_first = 0;
    uint32_t run_y0 = y0, run_y1 = y0;
    auto span_of = [&](uint32_t rows) { return uint64_t(rows - 1) * scanline + row_bytes; };
    auto flush = [&] {
      if (run_y1 == run_y0) return;
      std::byte* dst_row = out.data() + (run_y0 - y0) * row_bytes;
      const uint64_t span = span_of(run_y1 - run_y0);
      if (full_rows) {
        pread_exact(fd, path, run_first, std::span(dst_row, span));
      } else if (span <= kMaxSpanBytes) {
        scratch.resize(span);
        pread_exact(fd, path, run_first, scratch);
        for (uint32_t y = run_y0; y < run_y1; ++y) {
          std::memcpy(dst_row + (y - run_y0) * row_bytes, scratch.data() + (y - run_y0) * scanline,
                      row_bytes);
        }
      } else {  // rows too long to gather: each straight into place
        for (uint32_t y = run_y0; y < run_y1; ++y) {
          pread_exact(fd, path, run_first + uint64_t(y - run_y0) * scanline,
                      std::span(dst_row + (y - run_y0) * row_bytes, row_bytes));
        }
      }
    };
    const uint32_t rps = l.rows_per_strip;
    for (uint32_t strip = y0 / rps; strip * rps < y1; ++strip) {
      const uint32_t sy0 = strip * rps;
      const uint32_t cy0 = std::max(y0, sy0), cy1 = std::min(y1, sy0 + rps);
      const auto [base, count] = strip_at(strip);
      const uint64_t first = base + uint64_t(cy0 - sy0) * scanline + x0 * esize;
      if (first + span_of(cy1 - cy0) > base + count) {
        throw InputError(describe(path, fmt::format("page {}: strip {} holds {} bytes, too few "
                                                    "for its rows",
                                                    slice.page, strip, count)));
      }
      const bool continues = run_y1 > run_y0 && cy0 == run_y1 &&
                             first == run_first + uint64_t(cy0 - run_y0) * scanline &&
                             (full_rows || span_of(cy1 - run_y0) <= kMaxSpanBytes);
      if (!continues) {
        flush();
        run_first = first;
        run_y0 = cy0;
      }
      run_y1 = cy1;
    }
    flush();
    to_host_order(out, esize, slice.big_endian ? ByteOrder::kBig : ByteOrder::kLittle);
  }

  std::vector<std::string> files_;
  std::vector<Slice> slices_;
};

}  // namespace

bool folder_has_tiff(const std::string& path) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    const std::string name = e.path().filename().string();
    if (!name.empty() && name.front() != '.' && is_tiff_name(name)) return true;
  }
  return false;
}

bool looks_like_tiff_spec(const std::string& spec) {
  const std::string n = header_text::lower(spec);
  return is_tiff_name(n) || ends_with(n, ".txt") || ends_with(n, ".lst") ||
         fs::path(spec).filename().string().find_first_of("*?[") != std::string::npos;
}

std::unique_ptr<VolumeReader> open_tiff_volume(const std::string& spec,
                                               const VolumeOpenOptions& options) {
  const std::vector<std::string> files = slice_files(spec);
  std::vector<Slice> slices;
  bool big_tiff = false;
  for (uint32_t f = 0; f < files.size(); ++f) {
    TiffHandle h(files[f]);
    big_tiff = big_tiff || TIFFIsBigTIFF(h.get());
    for (uint32_t page = 0;; ++page) {
      Slice s;
      s.file = f;
      s.page = page;
      s.dir_offset = TIFFCurrentDirOffset(h.get());
      s.layout = read_layout(h, page);
      s.big_endian = TIFFIsBigEndian(h.get()) != 0;
      const uint32_t strips = TIFFNumberOfStrips(h.get());
      if (raw_strips(s.layout) && strips <= kMaxKeptStrips) {
        for (uint32_t i = 0; i < strips; ++i) {
          s.strips.push_back(TIFFGetStrileOffset(h.get(), i));
          s.strips.push_back(TIFFGetStrileByteCount(h.get(), i));
        }
      }
      slices.push_back(std::move(s));
      if (TIFFLastDirectory(h.get())) break;
      if (!TIFFReadDirectory(h.get())) {
        throw InputError(describe(files[f], fmt::format("page {}: {}", page + 1, h.take_error())));
      }
    }
  }
  const bool multi_page = slices.size() != files.size();
  const SliceLayout& first = slices.front().layout;
  for (const Slice& s : slices) {
    const SliceLayout& l = s.layout;
    if (l.width != first.width || l.height != first.height || l.type != first.type) {
      throw InputError(
          describe(slice_name(files, s, multi_page),
                   fmt::format("slice {} is {}x{} {}, expected {}x{} {} like slice 0 ({})",
                               &s - slices.data(), l.width, l.height, voxel_type_name(l.type),
                               first.width, first.height, voxel_type_name(first.type),
                               slice_name(files, slices.front(), multi_page))));
    }
  }

  VolumeInfo info;
  info.path = spec;
  info.format = "tiff";
  info.dims = {first.width, first.height, static_cast<int64_t>(slices.size())};
  info.type = first.type;
  info.byte_order = ByteOrder::kLittle;  // read_box returns host order; libtiff swaps
  if (options.spacing) info.spacing = *options.spacing;
  info.compressed = first.compression != COMPRESSION_NONE;
  info.data_files = files;
  info.details.emplace_back(
      "slices", fmt::format("{} from {} file{}{}", slices.size(), files.size(),
                            files.size() == 1 ? "" : "s", big_tiff ? " (BigTIFF)" : ""));
  info.details.emplace_back(
      "layout", first.tiled ? fmt::format("tiles of {}x{}, {}", first.tile_width, first.tile_height,
                                          compression_name(first.compression))
                            : fmt::format("strips of {} rows, {}", first.rows_per_strip,
                                          compression_name(first.compression)));
  return std::make_unique<TiffStackReader>(std::move(info), files, std::move(slices));
}

}  // namespace svx
