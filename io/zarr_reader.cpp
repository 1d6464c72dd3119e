#include "io/zarr_reader.h"

#include <blosc.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/durable_file.h"
#include "core/error.h"
#include "io/byte_order.h"
#include "io/dense_volume_reader.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

enum class Codec { kNone, kZlib, kBlosc };

struct ZarrArray {
  std::string dir;
  std::vector<int64_t> shape, chunks;
  std::array<int, 3> axis{};  // array axes of x, y, z
  VoxelType type = VoxelType::kU8;
  ByteOrder order = ByteOrder::kLittle;
  bool fortran = false;
  char separator = '.';
  Codec codec = Codec::kNone;
  std::string codec_text;
  std::vector<std::byte> fill;  // one element, in the file's byte order
};

json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(describe(path, "cannot open"));
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(describe_at(path, e.byte, std::string("invalid JSON: ") + e.what()));
  }
}

std::string join(const std::vector<int64_t>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + std::to_string(v[i]);
  return s;
}

std::vector<int64_t> int_list(const json& j, const std::string& path, const char* key) {
  if (!j.contains(key) || !j[key].is_array()) {
    throw InputError(describe(path, fmt::format("'{}' must be a list of integers", key)));
  }
  std::vector<int64_t> out;
  for (const json& v : j[key]) {
    if (!v.is_number_integer() || v.get<int64_t>() < 0) {
      throw InputError(describe(
          path, fmt::format("'{}' holds {}, expected non-negative integers", key, v.dump())));
    }
    out.push_back(v.get<int64_t>());
  }
  return out;
}

void parse_dtype(ZarrArray& a, const json& z, const std::string& path) {
  const std::string d = z.value("dtype", std::string());
  const std::string kind = d.size() == 3 ? d.substr(1) : "";
  const char o = d.empty() ? ' ' : d[0];
  if (kind == "u1" && (o == '|' || o == '<' || o == '>')) {
    a.type = VoxelType::kU8;
  } else if ((kind == "u2" || kind == "i2" || kind == "f4") && (o == '<' || o == '>')) {
    a.type = kind == "u2" ? VoxelType::kU16 : kind == "i2" ? VoxelType::kI16 : VoxelType::kF32;
    a.order = o == '>' ? ByteOrder::kBig : ByteOrder::kLittle;
  } else {
    throw InputError(describe(path, fmt::format("dtype '{}' is not supported (supported: |u1, "
                                                "<u2, >u2, <i2, >i2, <f4, >f4)",
                                                d)));
  }
}

void parse_fill(ZarrArray& a, const json& z, const std::string& path) {
  const std::size_t esize = voxel_type_size(a.type);
  a.fill.assign(esize, std::byte{0});
  const json f = z.contains("fill_value") ? z["fill_value"] : json();
  if (f.is_null()) return;
  double v = 0;
  if (f.is_number()) {
    v = f.get<double>();
  } else if (f.is_string() && a.type == VoxelType::kF32) {
    const std::string s = f.get<std::string>();
    if (s == "NaN") {
      v = std::numeric_limits<double>::quiet_NaN();
    } else if (s == "Infinity") {
      v = std::numeric_limits<double>::infinity();
    } else if (s == "-Infinity") {
      v = -std::numeric_limits<double>::infinity();
    } else {
      throw InputError(describe(path, fmt::format("fill_value '{}' is not a number", s)));
    }
  } else {
    throw InputError(describe(path, fmt::format("fill_value {} is not a number", f.dump())));
  }
  auto put = [&](auto value) { std::memcpy(a.fill.data(), &value, sizeof value); };
  // An integer type's fill value must be one of its values (converting -1 or 1e9 to uint8_t is
  // undefined behaviour; found by fuzz/fuzz_zarr).
  const auto [lo, hi] = a.type == VoxelType::kU8    ? std::pair{0.0, 255.0}
                        : a.type == VoxelType::kU16 ? std::pair{0.0, 65535.0}
                        : a.type == VoxelType::kI16 ? std::pair{-32768.0, 32767.0}
                                                    : std::pair{-HUGE_VAL, HUGE_VAL};
  if (a.type != VoxelType::kF32 && !(v >= lo && v <= hi && v == std::floor(v))) {
    throw InputError(describe(
        path, fmt::format("fill_value {} is not a {} value", f.dump(), voxel_type_name(a.type))));
  }
  if (a.type == VoxelType::kF32 && std::isfinite(v) &&
      std::fabs(v) > double(std::numeric_limits<float>::max())) {
    throw InputError(describe(path, fmt::format("fill_value {} is beyond float32", f.dump())));
  }
  switch (a.type) {
    case VoxelType::kU8:
      put(static_cast<uint8_t>(v));
      break;
    case VoxelType::kU16:
      put(static_cast<uint16_t>(v));
      break;
    case VoxelType::kI16:
      put(static_cast<int16_t>(v));
      break;
    case VoxelType::kF32:
      put(static_cast<float>(v));
      break;
  }
  to_host_order(a.fill, esize, a.order);  // a swap: host order -> the file's order
}

void parse_compressor(ZarrArray& a, const json& z, const std::string& path) {
  if (z.contains("filters") && !z["filters"].is_null() &&
      !(z["filters"].is_array() && z["filters"].empty())) {
    throw InputError(describe(
        path, fmt::format("filters {} are not supported (only null)", z["filters"].dump())));
  }
  const json c = z.contains("compressor") ? z["compressor"] : json();
  if (c.is_null()) {
    a.codec = Codec::kNone;
    a.codec_text = "none";
    return;
  }
  const std::string id = c.is_object() ? c.value("id", std::string()) : std::string();
  if (id == "zlib" || id == "gzip") {
    a.codec = Codec::kZlib;
    a.codec_text = id;
  } else if (id == "blosc") {
    a.codec = Codec::kBlosc;
    a.codec_text = fmt::format("blosc ({}, shuffle {})", c.value("cname", std::string("?")),
                               c.contains("shuffle") ? c["shuffle"].dump() : "?");
  } else {
    throw InputError(describe(path, fmt::format("compressor {} is not supported (supported: null, "
                                                "zlib, gzip, blosc)",
                                                c.dump())));
  }
}

// The spatial axes from OME-NGFF "axes" (names or objects), else the last three.
std::array<int, 3> spatial_axes(const json& axes, std::size_t ndim, const std::string& path) {
  std::vector<int> space;
  std::array<int, 3> xyz{-1, -1, -1};
  if (axes.is_array() && axes.size() == ndim) {
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const json& ax = axes[i];
      const std::string name = ax.is_string() ? ax.get<std::string>() : ax.value("name", "");
      const std::string type = ax.is_object() ? ax.value("type", "") : "";
      if (type == "space" || name == "x" || name == "y" || name == "z") {
        space.push_back(int(i));
        if (name == "x") xyz[0] = int(i);
        if (name == "y") xyz[1] = int(i);
        if (name == "z") xyz[2] = int(i);
      }
    }
    if (space.size() != 3) {
      throw InputError(describe(path, fmt::format("axes {} name {} spatial axes, expected 3",
                                                  axes.dump(), space.size())));
    }
    if (xyz[0] >= 0 && xyz[1] >= 0 && xyz[2] >= 0) return xyz;
    return {space[2], space[1], space[0]};
  }
  const int n = int(ndim);
  return {n - 1, n - 2, n - 3};
}

ZarrArray parse_array(const std::string& dir, const json& axes) {
  const std::string path = (fs::path(dir) / ".zarray").string();
  const json z = read_json(path);
  if (z.value("zarr_format", 0) != 2) {
    throw InputError(describe(
        path,
        fmt::format("zarr_format {}, expected 2",
                    z.contains("zarr_format") ? z["zarr_format"].dump() : std::string("missing"))));
  }
  ZarrArray a;
  a.dir = dir;
  a.shape = int_list(z, path, "shape");
  a.chunks = int_list(z, path, "chunks");
  if (a.shape.size() < 3 || a.chunks.size() != a.shape.size()) {
    throw InputError(describe(path, fmt::format("shape [{}] with chunks [{}]: expected at least 3 "
                                                "dimensions and one chunk length per dimension",
                                                join(a.shape, ", "), join(a.chunks, ", "))));
  }
  for (std::size_t i = 0; i < a.shape.size(); ++i) {
    if (a.shape[i] == 0 || a.chunks[i] == 0) {
      throw InputError(describe(path, "shape and chunks must be positive"));
    }
  }
  a.axis = spatial_axes(axes, a.shape.size(), path);
  for (std::size_t i = 0; i < a.shape.size(); ++i) {
    const bool spatial = int(i) == a.axis[0] || int(i) == a.axis[1] || int(i) == a.axis[2];
    if (!spatial && a.shape[i] != 1) {
      throw InputError(describe(path, fmt::format("axis {} has length {}: only the three spatial "
                                                  "axes may be longer than 1",
                                                  i, a.shape[i])));
    }
  }
  parse_dtype(a, z, path);
  const std::string order = z.value("order", std::string("C"));
  if (order != "C" && order != "F") {
    throw InputError(describe(path, fmt::format("order '{}', expected \"C\" or \"F\"", order)));
  }
  a.fortran = order == "F";
  const std::string sep = z.value("dimension_separator", std::string("."));
  if (sep != "." && sep != "/") {
    throw InputError(describe(path, fmt::format("dimension_separator '{}', expected \".\" or "
                                                "\"/\"",
                                                sep)));
  }
  a.separator = sep[0];
  parse_compressor(a, z, path);
  parse_fill(a, z, path);
  return a;
}

// The whole file into out; false when it does not exist.
bool read_whole_file(const std::string& path, std::vector<std::byte>& out) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return false;
    throw IoError(describe_errno(path, "cannot open the chunk", errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw IoError(describe_errno(path, "cannot stat the chunk", e));
  }
  out.resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  const int err = read_all_at(fd, std::span<std::byte>(out), 0, done);
  ::close(fd);
  if (err != 0) throw IoError(describe_errno(path, "read failed", err));
  if (done < out.size()) throw InputError(describe_at(path, done, "chunk file shrank while read"));
  return true;
}

class ZarrReader final : public VolumeReader {
 public:
  ZarrReader(VolumeInfo info, ZarrArray array) : a_(std::move(array)) { info_ = std::move(info); }

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    check_box(info_, box, dst.size());
    if (box.empty()) return;
    const std::size_t esize = voxel_type_size(info_.type);
    const std::size_t n = a_.chunks.size();
    // Element strides inside a chunk, per array axis.
    std::vector<int64_t> stride(n);
    int64_t s = 1;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = a_.fortran ? k : n - 1 - k;
      stride[i] = s;
      s *= a_.chunks[i];
    }
    const std::size_t chunk_bytes = static_cast<std::size_t>(s) * esize;
    Placement p{.esize = esize,
                .lo = {box.lo.x, box.lo.y, box.lo.z},
                .hi = {box.hi.x, box.hi.y, box.hi.z},
                .size = box.size()};
    for (int d = 0; d < 3; ++d) {
      p.clen[d] = a_.chunks[std::size_t(a_.axis[d])];
      p.cstride[d] = stride[std::size_t(a_.axis[d])];
    }
    // The chunks the box touches, decoded side by side (each writes its own part of dst): a
    // compressed chunk's read is its decompression.
    std::vector<std::array<int64_t, 3>> touched;
    for (int64_t cz = p.lo[2] / p.clen[2]; cz * p.clen[2] < p.hi[2]; ++cz)
      for (int64_t cy = p.lo[1] / p.clen[1]; cy * p.clen[1] < p.hi[1]; ++cy)
        for (int64_t cx = p.lo[0] / p.clen[0]; cx * p.clen[0] < p.hi[0]; ++cx)
          touched.push_back({cx, cy, cz});
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, touched.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        std::vector<std::byte> compressed, chunk(chunk_bytes);
                        std::vector<int64_t> index(n, 0);
                        for (std::size_t t = r.begin(); t != r.end(); ++t)
                          copy_chunk(p, touched[t], index, compressed, chunk, dst);
                      });
    to_host_order(dst, esize, a_.order);
  }

 private:
  // Where a box lies in the chunk grid: its corners, the chunk edge and element stride per box
  // axis (x, y, z), its size and the element size.
  struct Placement {
    std::size_t esize = 0;
    std::array<int64_t, 3> lo{}, hi{}, clen{}, cstride{};
    Index3 size;
  };

  // Chunk c (grid coordinates, box axes) loaded and its part of the box copied into dst (fill
  // values where the chunk's file does not exist). index, compressed and chunk are the calling
  // task's buffers.
  void copy_chunk(const Placement& p, std::array<int64_t, 3> c, std::vector<int64_t>& index,
                  std::vector<std::byte>& compressed, std::vector<std::byte>& chunk,
                  std::span<std::byte> dst) const {
    const std::size_t esize = p.esize;
    for (int d = 0; d < 3; ++d) index[std::size_t(a_.axis[d])] = c[std::size_t(d)];
    const std::string key = join(index, a_.separator == '/' ? "/" : ".");
    std::array<int64_t, 3> c0{}, o0{}, o1{};
    for (std::size_t d = 0; d < 3; ++d) {
      c0[d] = c[d] * p.clen[d];
      o0[d] = std::max(p.lo[d], c0[d]);
      o1[d] = std::min(p.hi[d], c0[d] + p.clen[d]);
    }
    const bool present = load_chunk(key, compressed, chunk, o0[2] - c0[2], o1[2] - c0[2]);
    const std::size_t count = static_cast<std::size_t>(o1[0] - o0[0]);
    for (int64_t z = o0[2]; z < o1[2]; ++z) {
      for (int64_t y = o0[1]; y < o1[1]; ++y) {
        std::byte* out = dst.data() + static_cast<std::size_t>(
                                          ((z - p.lo[2]) * p.size.y + (y - p.lo[1])) * p.size.x +
                                          (o0[0] - p.lo[0])) *
                                          esize;
        if (!present) {
          for (std::size_t i = 0; i < count; ++i)
            std::memcpy(out + i * esize, a_.fill.data(), esize);
          continue;
        }
        const int64_t base = (z - c0[2]) * p.cstride[2] + (y - c0[1]) * p.cstride[1] +
                             (o0[0] - c0[0]) * p.cstride[0];
        const std::byte* in = chunk.data() + static_cast<std::size_t>(base) * esize;
        if (p.cstride[0] == 1) {
          std::memcpy(out, in, count * esize);
        } else {
          const std::size_t step = static_cast<std::size_t>(p.cstride[0]) * esize;
          for (std::size_t i = 0; i < count; ++i)
            std::memcpy(out + i * esize, in + i * step, esize);
        }
      }
    }
  }

  // Fills chunk with the decompressed chunk `key`; false when its file does not exist.
  // Uncompressed C-order chunks whose z-planes are contiguous (every array axis before z has
  // chunk length 1) are read only for the planes [z0, z1) the box needs.
  bool load_chunk(const std::string& key, std::vector<std::byte>& compressed,
                  std::vector<std::byte>& chunk, int64_t z0, int64_t z1) const {
    const std::string path = (fs::path(a_.dir) / key).string();
    const std::size_t expected = chunk_size();
    if (a_.codec == Codec::kNone && z_planes_contiguous()) {
      const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) {
        if (errno == ENOENT) return false;
        throw IoError(describe_errno(path, "cannot open the chunk", errno));
      }
      struct stat st {};
      const bool sized = ::fstat(fd, &st) == 0;
      const std::size_t plane = expected / std::size_t(a_.chunks[std::size_t(a_.axis[2])]);
      chunk.resize(expected);
      std::size_t done = 0;
      const std::size_t first = std::size_t(z0) * plane, count = std::size_t(z1 - z0) * plane;
      int error = 0;
      if (sized && std::size_t(st.st_size) == expected) {
        error = read_all_at(fd, std::span<std::byte>(chunk).subspan(first, count), first, done);
        if (error == 0 && done < count) error = EIO;  // the file shrank while read
      }
      ::close(fd);
      if (!sized || error) throw IoError(describe_errno(path, "cannot read the chunk", error));
      if (std::size_t(st.st_size) != expected) {
        throw InputError(describe(path, fmt::format("chunk holds {} bytes, expected {} ({} "
                                                    "elements of {})",
                                                    st.st_size, expected, join(a_.chunks, " x "),
                                                    voxel_type_name(info_.type))));
      }
      return true;
    }
    if (!read_whole_file(path, a_.codec == Codec::kNone ? chunk : compressed)) return false;
    auto wrong_size = [&](std::size_t got) {
      return InputError(describe(
          path, fmt::format("chunk holds {} bytes once decompressed, "
                            "expected {} ({} elements of {})",
                            got, expected, join(a_.chunks, " x "), voxel_type_name(info_.type))));
    };
    switch (a_.codec) {
      case Codec::kNone:
        if (chunk.size() != expected) throw wrong_size(chunk.size());
        break;
      case Codec::kZlib: {
        chunk.resize(expected);
        z_stream s{};
        if (inflateInit2(&s, 15 + 32) != Z_OK) throw IoError(describe(path, "inflateInit2 failed"));
        s.next_in = reinterpret_cast<Bytef*>(compressed.data());
        s.avail_in = static_cast<uInt>(compressed.size());
        s.next_out = reinterpret_cast<Bytef*>(chunk.data());
        s.avail_out = static_cast<uInt>(chunk.size());
        const int rc = inflate(&s, Z_FINISH);
        const std::size_t got = s.total_out;
        const bool full = s.avail_out == 0;
        const std::string msg = s.msg ? s.msg : "";
        inflateEnd(&s);
        if (rc != Z_STREAM_END && full && msg.empty()) {
          throw InputError(describe(path, fmt::format("chunk holds more than the expected {} "
                                                      "bytes once decompressed",
                                                      expected)));
        }
        if (rc != Z_STREAM_END) {
          throw InputError(
              describe(path, fmt::format("corrupt or truncated {} data{}{}", a_.codec_text,
                                         msg.empty() ? "" : ": ", msg)));
        }
        if (got != expected) throw wrong_size(got);
        break;
      }
      case Codec::kBlosc: {
        std::size_t nbytes = 0;
        if (blosc_cbuffer_validate(compressed.data(), compressed.size(), &nbytes) != 0) {
          throw InputError(describe(path, "corrupt or truncated blosc data"));
        }
        if (nbytes != expected) throw wrong_size(nbytes);
        chunk.resize(expected);
        const int got = blosc_decompress_ctx(compressed.data(), chunk.data(), chunk.size(), 1);
        if (got < 0 || static_cast<std::size_t>(got) != expected) {
          throw InputError(describe(path, "corrupt or truncated blosc data"));
        }
        break;
      }
    }
    return true;
  }

  bool z_planes_contiguous() const {
    if (a_.fortran) return false;
    const int z = a_.axis[2];
    if (a_.axis[1] < z || a_.axis[0] < z) return false;
    for (int i = 0; i < z; ++i) {
      if (a_.chunks[std::size_t(i)] != 1) return false;
    }
    return true;
  }

  std::size_t chunk_size() const {
    std::size_t n = voxel_type_size(info_.type);
    for (int64_t c : a_.chunks) n *= static_cast<std::size_t>(c);
    return n;
  }

  ZarrArray a_;
};

std::unique_ptr<VolumeReader> open_zarr(const std::string& path);

}  // namespace

bool is_zarr_folder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) &&
         (fs::exists(fs::path(path) / ".zarray", ec) || fs::exists(fs::path(path) / ".zattrs", ec));
}

std::unique_ptr<VolumeReader> open_zarr_volume(const std::string& path) {
  // A key of another JSON type than the spec's (nlohmann::json's type_error, e.g.
  // "zarr_format": [2]) is bad input, not an internal error (found by fuzz/fuzz_zarr).
  try {
    return open_zarr(path);
  } catch (const json::exception& e) {
    throw InputError(describe(
        path, fmt::format("Zarr metadata (.zarray / .zattrs) not as the spec says: {}", e.what())));
  }
}

namespace {

std::unique_ptr<VolumeReader> open_zarr(const std::string& path) {
  std::error_code ec;
  std::string array_dir = path;
  json axes;
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  std::vector<double> scale;
  std::string ome;
  const fs::path attrs_path = fs::path(path) / ".zattrs";
  if (!fs::exists(fs::path(path) / ".zarray", ec) && fs::exists(attrs_path, ec)) {
    const json attrs = read_json(attrs_path.string());
    const std::string where = attrs_path.string();
    if (!attrs.contains("multiscales") || !attrs["multiscales"].is_array() ||
        attrs["multiscales"].empty()) {
      throw InputError(describe(where, "no .zarray here and no OME-NGFF 'multiscales' to follow"));
    }
    const json& ms = attrs["multiscales"][0];
    if (!ms.contains("datasets") || !ms["datasets"].is_array() || ms["datasets"].empty() ||
        !ms["datasets"][0].contains("path")) {
      throw InputError(describe(where, "multiscales[0] has no datasets[0].path"));
    }
    const json& level0 = ms["datasets"][0];
    array_dir = (fs::path(path) / level0["path"].get<std::string>()).string();
    if (ms.contains("axes")) axes = ms["axes"];
    // Scale of level 0, times the multiscale's own (applied after it), if given.
    auto apply_scales = [&](const json& transforms) {
      if (!transforms.is_array()) return;
      for (const json& t : transforms) {
        if (t.value("type", "") != "scale" || !t.contains("scale")) continue;
        const std::vector<double> s = t["scale"].get<std::vector<double>>();
        if (scale.empty()) scale.assign(s.size(), 1.0);
        if (s.size() != scale.size()) {
          throw InputError(describe(where, "scale transformations of different lengths"));
        }
        for (std::size_t i = 0; i < s.size(); ++i) scale[i] *= s[i];
      }
    };
    if (level0.contains("coordinateTransformations")) {
      apply_scales(level0["coordinateTransformations"]);
    }
    if (ms.contains("coordinateTransformations")) apply_scales(ms["coordinateTransformations"]);
    ome = fmt::format("multiscales level 0 of {} (path '{}'), version {}", ms["datasets"].size(),
                      level0["path"].get<std::string>(), ms.value("version", std::string("?")));
  }
  ZarrArray a = parse_array(array_dir, axes);
  const std::string zarray = (fs::path(array_dir) / ".zarray").string();
  if (!scale.empty()) {
    if (scale.size() != a.shape.size()) {
      throw InputError(
          describe(attrs_path.string(), fmt::format("scale has {} entries, the array {} dimensions",
                                                    scale.size(), a.shape.size())));
    }
    for (int d = 0; d < 3; ++d)
      spacing[std::size_t(d)] = scale[std::size_t(a.axis[std::size_t(d)])];
  }

  VolumeInfo info;
  info.path = path;
  info.format = "zarr";
  info.dims = {a.shape[std::size_t(a.axis[0])], a.shape[std::size_t(a.axis[1])],
               a.shape[std::size_t(a.axis[2])]};
  info.type = a.type;
  info.byte_order = a.order;
  info.spacing = spacing;
  info.compressed = a.codec != Codec::kNone;
  info.data_files = {zarray};
  std::vector<int64_t> grid;
  for (std::size_t i = 0; i < a.shape.size(); ++i) {
    grid.push_back((a.shape[i] + a.chunks[i] - 1) / a.chunks[i]);
  }
  info.details.emplace_back("chunks", fmt::format("grid {} of chunks {} (array order), {} order, "
                                                  "separator '{}'",
                                                  join(grid, " x "), join(a.chunks, " x "),
                                                  a.fortran ? "F" : "C", a.separator));
  info.details.emplace_back("codec", a.codec_text);
  if (!ome.empty()) info.details.emplace_back("ome-ngff", ome);
  return std::make_unique<ZarrReader>(std::move(info), std::move(a));
}

}  // namespace

}  // namespace svx
