#include "synth/volume_generator.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "core/error.h"
#include "synth/noise.h"
#include "synth/scene_file.h"

namespace svx::synth {
namespace {

// A shape worth visiting in the current slab, with what its rows need.
struct ActiveShape {
  const Shape* shape;
  const SceneShape* entry;
  double value;
  uint16_t sample;  // value quantised, for the label/sharp fast path
  Aabb box;         // bounds() inflated by the smoothing margin
};

// [begin, end) voxel indices whose centres may lie in `iv`, widened by one voxel so the
// rounding of ceil/floor can never drop a voxel; the exact test decides the rest.
std::pair<int64_t, int64_t> index_range(Interval iv, int64_t nx) {
  const double lo = std::max(0.0, std::ceil(iv.lo - 0.5) - 1.0);
  const double hi = std::min(static_cast<double>(nx), std::floor(iv.hi - 0.5) + 2.0);
  if (!(lo < hi)) return {0, 0};
  return {static_cast<int64_t>(lo), static_cast<int64_t>(hi)};
}

template <class T>
void store(std::byte* out, int64_t i, uint16_t sample) {
  T v = static_cast<T>(sample);
  if constexpr (sizeof(T) > 1 && std::endian::native == std::endian::big) {
    v = static_cast<T>((v >> 8) | (v << 8));
  }
  std::memcpy(out + i * static_cast<int64_t>(sizeof(T)), &v, sizeof(T));
}

// Fills `row_count` rows of voxels [x0, x1), row r being voxel row (y, z) = row_at(r), x fastest;
// the rows lie in z-planes [z_first, z_last]. Every voxel is the same pure function of the
// scene and its index whatever the box, so a box holds exactly the bytes of the whole volume.
template <class T, class RowAt>
void fill_typed(const Scene& scene, int64_t x0, int64_t x1, int64_t row_count, int64_t z_first,
                int64_t z_last, RowAt row_at, std::byte* out) {
  const int64_t nx = x1 - x0;
  const uint16_t max = scene.max_value();
  const bool smooth = scene.smooth();
  const bool noisy = scene.noisy();
  const bool graded = scene.has_gradients();
  const bool sharp_exact = !smooth && !noisy && !graded;
  const double margin = smooth ? scene.smooth_width : 0.0;
  const Vec3 sp = scene.spacing;
  const double max_spacing = std::max({sp.x, sp.y, sp.z});

  // Cull by z for the whole range once; rows then test y and their x-extent (world units).
  const double z_lo = static_cast<double>(z_first) * sp.z;
  const double z_hi = static_cast<double>(z_last + 1) * sp.z;
  std::vector<ActiveShape> active;
  for (const SceneShape& s : scene.shapes) {
    Aabb box = bounds(s.shape);
    const Vec3 m{margin + max_spacing, margin + max_spacing, margin + max_spacing};
    box = {box.min - m, box.max + m};
    if (box.max.z < z_lo || box.min.z > z_hi) continue;
    active.push_back({&s.shape, &s, s.value, quantize(s.value, max), box});
  }
  const uint16_t background = quantize(scene.background, max);
  const bool unit = scene.unit_spacing();

  tbb::parallel_for(
      tbb::blocked_range<int64_t>(0, row_count), [&](const tbb::blocked_range<int64_t>& rows) {
        std::vector<double> values;  // per-task scratch row for the intensity paths
        std::vector<uint16_t> samples;
        if (sharp_exact) {
          samples.resize(static_cast<std::size_t>(nx));
        } else {
          values.resize(static_cast<std::size_t>(nx));
        }
        for (int64_t row = rows.begin(); row != rows.end(); ++row) {
          // Not a structured binding: the shape lambda below uses j and k, and clang 14 (the
          // fuzz build) cannot capture a binding.
          const auto row_jk = row_at(row);
          const int64_t j = row_jk.first, k = row_jk.second;
          const Vec3 row_point = scene.sample_point(0, j, k);
          std::byte* row_out = out + row * nx * static_cast<int64_t>(sizeof(T));
          if (sharp_exact) {
            std::fill(samples.begin(), samples.end(), background);
          } else if (scene.background_gradient == Vec3{}) {
            std::fill(values.begin(), values.end(), scene.background);
          } else {
            for (int64_t i = x0; i < x1; ++i) {
              values[static_cast<std::size_t>(i - x0)] =
                  scene.background_at(scene.sample_point(i, j, k));
            }
          }
          for (const ActiveShape& a : active) {
            if (row_point.y < a.box.min.y || row_point.y > a.box.max.y ||
                row_point.z < a.box.min.z || row_point.z > a.box.max.z) {
              continue;
            }
            const auto extent = x_extent(*a.shape, row_point.y, row_point.z, margin);
            if (!extent) continue;
            // index_range works on voxel-centre coordinates i + 0.5. Not a structured binding:
            // clang 14 (the fuzz build) cannot capture one.
            const Interval iv = unit ? *extent : Interval{extent->lo / sp.x, extent->hi / sp.x};
            const auto range = index_range(iv, scene.dims.x);
            const int64_t i0 = std::max(range.first, x0), i1 = std::min(range.second, x1);
            const SceneShape& shape_entry = *a.entry;
            // Dispatch on the shape type once per row so the per-voxel test is inlined.
            std::visit(
                [&](const auto& shape) {
                  for (int64_t i = i0; i < i1; ++i) {
                    const Vec3 p = scene.sample_point(i, j, k);
                    const auto u = static_cast<std::size_t>(i - x0);
                    if (smooth) {
                      const double c =
                          smooth_coverage(signed_distance(shape, p), scene.smooth_width);
                      if (c > 0.0) {
                        values[u] = blend(values[u],
                                          graded ? scene.shape_value(shape_entry, p) : a.value, c);
                      }
                    } else if (contains(shape, p)) {
                      if (sharp_exact) {
                        samples[u] = a.sample;
                      } else {
                        values[u] = graded ? scene.shape_value(shape_entry, p) : a.value;
                      }
                    }
                  }
                },
                *a.shape);
          }
          for (int64_t i = x0; i < x1; ++i) {
            const auto u = static_cast<std::size_t>(i - x0);
            uint16_t sample;
            if (sharp_exact) {
              sample = samples[u];
            } else {
              double v = values[u];
              if (noisy) v += scene.noise_sigma * gaussian_noise(scene.seed, i, j, k);
              sample = quantize(v, max);
            }
            store<T>(row_out, i - x0, sample);
          }
        }
      });
}

// A file being written under a temporary name; removed unless committed.
class PartialFile {
 public:
  explicit PartialFile(std::string final_path)
      : final_(std::move(final_path)), temp_(final_ + ".partial") {
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError(describe_errno(temp_, "cannot create output file", errno));
  }
  PartialFile(const PartialFile&) = delete;
  PartialFile& operator=(const PartialFile&) = delete;
  ~PartialFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(temp_.c_str());
  }

  // Reserves the space up front so a full disk is reported before hours of work; filesystems
  // without fallocate just skip this (the writes still report ENOSPC).
  void reserve(uint64_t bytes) {
    if (bytes == 0) return;
    if (::fallocate(fd_, 0, 0, static_cast<off_t>(bytes)) != 0 && errno != EOPNOTSUPP &&
        errno != ENOSYS) {
      throw IoError(describe_errno(temp_, fmt::format("cannot reserve {} bytes", bytes), errno));
    }
  }

  void write(const void* data, std::size_t size) {
    const auto* p = static_cast<const char*>(data);
    while (size > 0) {
      const ssize_t n = ::write(fd_, p, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw IoError(describe_errno(temp_, "write failed", errno));
      }
      p += n;
      size -= static_cast<std::size_t>(n);
    }
  }

  void finish(bool sync) {
    if (sync && ::fsync(fd_) != 0) throw IoError(describe_errno(temp_, "fsync failed", errno));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw IoError(describe_errno(temp_, "close failed", errno));
  }

  void commit() {
    if (::rename(temp_.c_str(), final_.c_str()) != 0) {
      throw IoError(describe_errno(final_, "cannot rename " + temp_ + " to it", errno));
    }
    committed_ = true;
  }

  const std::string& temp_path() const { return temp_; }

 private:
  std::string final_;
  std::string temp_;
  int fd_ = -1;
  bool committed_ = false;
};

void sync_directory(const std::string& file_path) {
  const std::filesystem::path parent = std::filesystem::path(file_path).parent_path();
  const char* dir = parent.empty() ? "." : parent.c_str();
  const int fd = ::open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // The files are renamed; a directory we cannot open is not an error.
  ::fsync(fd);
  ::close(fd);
}

std::string nhdr_text(const Scene& scene, const std::string& raw_name,
                      const std::string& scene_name) {
  return fmt::format(
      "NRRD0004\n"
      "# svx synth: analytic {} scene; exact description in {}\n"
      "type: {}\n"
      "dimension: 3\n"
      "sizes: {} {} {}\n"
      "spacings: {} {} {}\n"
      "endian: little\n"
      "encoding: raw\n"
      "data file: {}\n",
      value_kind_name(scene.kind), scene_name, scene.type == VoxelType::kU16 ? "uint16" : "uint8",
      scene.dims.x, scene.dims.y, scene.dims.z, scene.spacing.x, scene.spacing.y, scene.spacing.z,
      raw_name);
}

}  // namespace

void fill_rows(const Scene& scene, int64_t row_begin, int64_t row_end, std::span<std::byte> out) {
  const std::size_t sample = scene.type == VoxelType::kU16 ? 2 : 1;
  const auto expected = static_cast<std::size_t>(row_end - row_begin) *
                        static_cast<std::size_t>(scene.dims.x) * sample;
  if (row_begin < 0 || row_end < row_begin || row_end > scene.dims.y * scene.dims.z ||
      out.size() != expected) {
    throw std::invalid_argument(
        fmt::format("fill_rows: rows [{}, {}) and {} bytes do not fit a {}x{}x{} volume", row_begin,
                    row_end, out.size(), scene.dims.x, scene.dims.y, scene.dims.z));
  }
  if (row_begin == row_end) return;
  const int64_t ny = scene.dims.y;
  const auto row_at = [&](int64_t r) {
    return std::pair<int64_t, int64_t>{(row_begin + r) % ny, (row_begin + r) / ny};
  };
  const int64_t rows = row_end - row_begin, z_first = row_begin / ny, z_last = (row_end - 1) / ny;
  if (sample == 2) {
    fill_typed<uint16_t>(scene, 0, scene.dims.x, rows, z_first, z_last, row_at, out.data());
  } else {
    fill_typed<uint8_t>(scene, 0, scene.dims.x, rows, z_first, z_last, row_at, out.data());
  }
}

void fill_box(const Scene& scene, const Box3& box, std::span<std::byte> out) {
  const std::size_t sample = scene.type == VoxelType::kU16 ? 2 : 1;
  if (!Box3{{0, 0, 0}, scene.dims}.contains(box) || box.empty() ||
      out.size() != static_cast<std::size_t>(box.volume()) * sample) {
    throw std::invalid_argument(fmt::format(
        "fill_box: box [{}, {}) x [{}, {}) x [{}, {}) and {} bytes do not fit a {}x{}x{} volume",
        box.lo.x, box.hi.x, box.lo.y, box.hi.y, box.lo.z, box.hi.z, out.size(), scene.dims.x,
        scene.dims.y, scene.dims.z));
  }
  const int64_t ny = box.hi.y - box.lo.y;
  const auto row_at = [&](int64_t r) {
    return std::pair<int64_t, int64_t>{box.lo.y + r % ny, box.lo.z + r / ny};
  };
  const int64_t rows = ny * (box.hi.z - box.lo.z);
  if (sample == 2) {
    fill_typed<uint16_t>(scene, box.lo.x, box.hi.x, rows, box.lo.z, box.hi.z - 1, row_at,
                         out.data());
  } else {
    fill_typed<uint8_t>(scene, box.lo.x, box.hi.x, rows, box.lo.z, box.hi.z - 1, row_at,
                        out.data());
  }
}

GenerateResult generate_volume(const Scene& scene, const std::string& nhdr_path,
                               const GenerateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  constexpr std::string_view kSuffix = ".nhdr";
  if (nhdr_path.size() <= kSuffix.size() || !nhdr_path.ends_with(kSuffix)) {
    throw InputError(describe(nhdr_path, "the output must be a detached NRRD header (*.nhdr)"));
  }
  scene.validate(nhdr_path);

  GenerateResult result;
  const std::string stem = nhdr_path.substr(0, nhdr_path.size() - kSuffix.size());
  result.nhdr_path = nhdr_path;
  result.raw_path = stem + ".raw";
  result.scene_path = stem + ".scene.toml";
  const std::string raw_name = std::filesystem::path(result.raw_path).filename().string();
  const std::string scene_name = std::filesystem::path(result.scene_path).filename().string();

  const uint64_t sample = scene.type == VoxelType::kU16 ? 2 : 1;
  const uint64_t row_bytes = static_cast<uint64_t>(scene.dims.x) * sample;
  const int64_t rows = scene.dims.y * scene.dims.z;
  // Whole z-planes when one fits the budget, else runs of whole rows; never less than a row.
  int64_t rows_per_slab = static_cast<int64_t>(std::min<uint64_t>(
      std::max<uint64_t>(1, options.slab_bytes / row_bytes), static_cast<uint64_t>(rows)));
  if (rows_per_slab >= scene.dims.y) rows_per_slab -= rows_per_slab % scene.dims.y;
  const uint64_t total = row_bytes * static_cast<uint64_t>(rows);

  PartialFile raw(result.raw_path);
  raw.reserve(total);
  std::vector<std::byte> slab(static_cast<std::size_t>(rows_per_slab) * row_bytes);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  uint64_t written = 0;
  for (int64_t row = 0; row < rows; row += rows_per_slab) {
    const int64_t end = std::min(rows, row + rows_per_slab);
    const std::span<std::byte> bytes(slab.data(), static_cast<std::size_t>(end - row) * row_bytes);
    arena.execute([&] { fill_rows(scene, row, end, bytes); });
    raw.write(bytes.data(), bytes.size());
    written += bytes.size();
    ++result.slabs;
    if (options.progress) options.progress(written, total);
  }
  raw.finish(options.sync);

  PartialFile scene_file(result.scene_path);
  const std::string scene_text = format_scene(scene);
  scene_file.write(scene_text.data(), scene_text.size());
  scene_file.finish(options.sync);

  PartialFile header(result.nhdr_path);
  const std::string header_text = nhdr_text(scene, raw_name, scene_name);
  header.write(header_text.data(), header_text.size());
  header.finish(options.sync);

  // A stale header from an earlier run must not describe the new data while it is swapped in.
  if (::unlink(result.nhdr_path.c_str()) != 0 && errno != ENOENT) {
    throw IoError(describe_errno(result.nhdr_path, "cannot replace existing header", errno));
  }
  raw.commit();
  scene_file.commit();
  header.commit();
  if (options.sync) sync_directory(result.nhdr_path);

  result.bytes = written;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace svx::synth
