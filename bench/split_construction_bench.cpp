// Cost of one split voxel: label statistics and 2-means construction for each N and M, Lloyd
// against the exact solver, the error-fitted intensity construction (default) against the
// paper's threshold rule, and the plane encoder. Blocks are cut from a smooth random field
// with a sharp interface, so every outcome (constant, inseparable, split) occurs.
//
//   build/bench/svx_primitive_bench --benchmark_min_time=0.2

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/plane_codec.h"
#include "core/split_construction.h"

namespace svx {
namespace {

std::vector<std::vector<uint16_t>> make_blocks(const SplitParams& p, bool labels, int count) {
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int e = p.samples_per_edge();
  std::vector<std::vector<uint16_t>> blocks;
  for (int b = 0; b < count; ++b) {
    double nx = g(rng), ny = g(rng), nz = g(rng);
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    nx /= len, ny /= len, nz /= len;
    const double offset = u(rng) * e;  // about half the blocks are cut by the interface
    std::vector<uint16_t> block;
    for (int z = 0; z < e; ++z)
      for (int y = 0; y < e; ++y)
        for (int x = 0; x < e; ++x) {
          const bool inside = nx * (x - e / 2.0) + ny * (y - e / 2.0) + nz * (z - e / 2.0) > offset;
          block.push_back(labels ? uint16_t(inside ? 3 : 1)
                                 : uint16_t(std::clamp(
                                       std::lround((inside ? 170 : 60) + 6 * g(rng)), 0L, 255L)));
        }
    blocks.push_back(std::move(block));
  }
  return blocks;
}

void run(benchmark::State& state, bool labels, TwoMeansSolver solver,
         SplitChoice choice = SplitChoice::kError) {
  SplitParams p;
  p.choice = choice;
  p.block_width = int(state.range(0));
  p.overlap = int(state.range(1));
  p.solver = solver;
  const auto blocks = make_blocks(p, labels, 1024);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& block = blocks[i++ & 1023];
    const SplitResult r =
        labels ? construct_label_split(block, p) : construct_intensity_split(block, p);
    benchmark::DoNotOptimize(encode_split_plane(r.voxel, p));
  }
  // Voxels represented per second: N³ per split voxel.
  state.counters["voxels/s"] =
      benchmark::Counter(double(state.iterations()) * p.block_width * p.block_width * p.block_width,
                         benchmark::Counter::kIsRate);
}

void BM_LabelSplit(benchmark::State& s) {
  run(s, true, TwoMeansSolver::kLloyd);
}
void BM_IntensityLloyd(benchmark::State& s) {
  run(s, false, TwoMeansSolver::kLloyd);
}
void BM_IntensityExact(benchmark::State& s) {
  run(s, false, TwoMeansSolver::kExact);
}
// The paper's rule (SplitChoice::kThreshold), for the cost of the error-fitted default.
void BM_IntensityLloydThreshold(benchmark::State& s) {
  run(s, false, TwoMeansSolver::kLloyd, SplitChoice::kThreshold);
}

#define SVX_NM_ARGS ArgsProduct({{2, 4}, {0, 1, 2}})
BENCHMARK(BM_LabelSplit)->SVX_NM_ARGS;
BENCHMARK(BM_IntensityLloyd)->SVX_NM_ARGS;
BENCHMARK(BM_IntensityExact)->SVX_NM_ARGS;
BENCHMARK(BM_IntensityLloydThreshold)->SVX_NM_ARGS;

void BM_EncodePlane(benchmark::State& state) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::vector<Plane> planes(1024);
  for (auto& pl : planes) pl = {g(rng), g(rng), g(rng), 0.1f * g(rng)};
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(encode_plane(planes[i++ & 1023]));
}
BENCHMARK(BM_EncodePlane);

}  // namespace
}  // namespace svx

BENCHMARK_MAIN();
