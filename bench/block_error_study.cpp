// svx_block_errors: why split voxels lose on CT-like data (docs/ACCURACY.md, issue 15). For
// every leaf split voxel (N = 2) of a u8/u16 volume whose (N + 2M)³ block lies inside the volume,
// builds the split voxel with the paper's threshold rule and with the error-fitted construction
// (core/split_construction.h) and measures, on the N³ voxels it stands for, the squared error of
// the decoded split voxel against those voxels, and of the uniform mean. Blocks are classed by
// the range of their own samples against --noise (the scene's σ): "flat/noise" (range < 6σ)
// or "structure" (gradients and edges). Prints a Markdown table.
//
//   svx_block_errors VOLUME.nhdr --noise 250 [-M 2] [--threshold 10]

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.h"
#include "core/exit_codes.h"
#include "core/plane_codec.h"
#include "core/split_construction.h"
#include "io/volume_reader.h"

namespace {

using namespace svx;

struct Tally {
  uint64_t blocks = 0, samples = 0, split_old = 0, split_new = 0;
  double sse_old = 0, sse_new = 0, sse_mean = 0, sse_old_values = 0;
};

// Σ (v − reconstruction)² over the N³ own samples with the encoded plane.
double own_sse(const SplitParams& p, const std::vector<uint16_t>& block, const SplitVoxel& v) {
  const int n = p.block_width, m = p.overlap, e = p.samples_per_edge();
  const SplitVoxel dec{v.front, v.back,
                       v.is_uniform() ? Plane{} : decode_plane(encode_split_plane(v, p))};
  double s = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const float q[3] = {(float(x) + 0.5f) / float(n) - 0.5f,
                            (float(y) + 0.5f) / float(n) - 0.5f,
                            (float(z) + 0.5f) / float(n) - 0.5f};
        const double d = double(dec.sharp_value(q[0], q[1], q[2])) -
                         double(block[std::size_t((x + m) + e * ((y + m) + e * (z + m)))]);
        s += d * d;
      }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"per-block reconstruction error of the old and new intensity construction"};
  std::string input;
  double noise = 0, threshold = 10;
  int m = 2;
  app.add_option("input", input)->required();
  app.add_option("--noise", noise, "noise sigma of the scene (classes blocks)");
  app.add_option("-M", m, "overlap of the leaves");
  app.add_option("--threshold", threshold, "separation threshold");
  CLI11_PARSE(app, argc, argv);
  return svx::exit_code::run_guarded("svx_block_errors", [&] {
    const auto reader = open_volume(input);
    const VolumeInfo& info = reader->info();
    if (info.type != VoxelType::kU8 && info.type != VoxelType::kU16)
      throw InputError(input + ": expected u8 or u16");
    const Index3 d = info.dims;
    const std::size_t bytes = info.type == VoxelType::kU16 ? 2 : 1;
    std::vector<std::byte> raw(std::size_t(d.product()) * bytes);
    reader->read_box(Box3{{0, 0, 0}, d}, raw);
    auto at = [&](int64_t x, int64_t y, int64_t z) -> uint16_t {
      const std::size_t i = std::size_t(x + d.x * (y + d.y * z));
      if (bytes == 1) return uint16_t(std::to_integer<unsigned>(raw[i]));
      return uint16_t(std::to_integer<unsigned>(raw[2 * i]) |
                      std::to_integer<unsigned>(raw[2 * i + 1]) << 8);
    };
    SplitParams pn;
    pn.block_width = 2;
    pn.overlap = m;
    pn.separation_threshold = threshold;
    SplitParams po = pn;
    po.choice = SplitChoice::kThreshold;
    const int e = pn.samples_per_edge();
    Tally t[2];
    std::vector<uint16_t> block(std::size_t(e) * e * e);
    for (int64_t cz = 0; (cz + 1) * 2 + m <= d.z; ++cz)
      for (int64_t cy = 0; (cy + 1) * 2 + m <= d.y; ++cy)
        for (int64_t cx = 0; (cx + 1) * 2 + m <= d.x; ++cx) {
          if (cx * 2 < m || cy * 2 < m || cz * 2 < m) continue;
          std::size_t i = 0;
          uint16_t lo = 65535, hi = 0;
          for (int z = 0; z < e; ++z)
            for (int y = 0; y < e; ++y)
              for (int x = 0; x < e; ++x)
                block[i++] = at(cx * 2 - m + x, cy * 2 - m + y, cz * 2 - m + z);
          for (int z = 0; z < 2; ++z)
            for (int y = 0; y < 2; ++y)
              for (int x = 0; x < 2; ++x) {
                const uint16_t v = block[std::size_t((x + m) + e * ((y + m) + e * (z + m)))];
                lo = std::min(lo, v), hi = std::max(hi, v);
              }
          Tally& c = t[double(hi - lo) < 6 * noise ? 0 : 1];
          const SplitResult o = construct_intensity_split(block, po),
                            n = construct_intensity_split(block, pn);
          double mean = 0;
          for (int z = 0; z < 2; ++z)
            for (int y = 0; y < 2; ++y)
              for (int x = 0; x < 2; ++x)
                mean += block[std::size_t((x + m) + e * ((y + m) + e * (z + m)))];
          mean = std::floor(mean / 8 + 0.5);
          ++c.blocks;
          c.samples += 8;
          c.split_old += o.voxel.is_uniform() ? 0 : 1;
          c.split_new += n.voxel.is_uniform() ? 0 : 1;
          c.sse_old += own_sse(po, block, o.voxel);
          c.sse_new += own_sse(pn, block, n.voxel);
          c.sse_mean += own_sse(pn, block, SplitVoxel::uniform(uint16_t(mean)));
        }
    std::printf(
        "| blocks (own range vs 6σ = %g) | blocks | old split %% | new split %% | RMS old | RMS "
        "new | RMS uniform mean |\n|---|---|---|---|---|---|---|\n",
        6 * noise);
    const char* names[2] = {"flat / noise", "structure (gradients, edges)"};
    for (int k = 0; k < 2; ++k) {
      const Tally& c = t[k];
      if (c.blocks == 0) continue;
      std::printf(
          "| %s | %llu | %.1f | %.1f | %.1f | %.1f | %.1f |\n", names[k],
          (unsigned long long)c.blocks, 100.0 * double(c.split_old) / double(c.blocks),
          100.0 * double(c.split_new) / double(c.blocks), std::sqrt(c.sse_old / double(c.samples)),
          std::sqrt(c.sse_new / double(c.samples)), std::sqrt(c.sse_mean / double(c.samples)));
    }
    return svx::exit_code::kOk;
  });
}
