// The view-dependent cut's cost (render/lod_cut.h), the render thread's work before every frame:
// select_cut on a scene's database and camera, summaries already read (a steady frame), with the
// brick budget out of the way and at a quarter of the cut (a budget-limited cut: a cache smaller
// than the view needs).
//
//   build/render/svx_lod_cut_bench SCENE.toml [--width 1920 --height 1080] [benchmark flags]

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "db/database_reader.h"
#include "render/lod_cut.h"
#include "render/render_flags.h"
#include "render/summary_store.h"
#include "render/transfer_resolve.h"

namespace {

using namespace svx::render;

struct Scene {
  std::unique_ptr<svx::DatabaseReader> reader;
  std::unique_ptr<SummaryStore> summaries;
  TransferTable table;
  CameraView camera;
  CutSettings cut;
  uint64_t bricks = 0;
};
Scene* g_scene = nullptr;

void run(benchmark::State& state, uint32_t max_bricks) {
  Scene& s = *g_scene;
  CutSettings cs = s.cut;
  cs.max_bricks = max_bricks;
  LodCut cut;
  for (auto _ : state) {
    select_cut(*s.summaries, s.reader->header(), s.camera, s.table, cs, cut);  // as the renderer
    benchmark::DoNotOptimize(cut.nodes.data());
  }
  state.counters["nodes"] = double(cut.stats.nodes);
  state.counters["bricks"] = double(cut.stats.brick_leaves);
  state.counters["budget_limited"] = cut.stats.budget_limited ? 1 : 0;
}

void BM_Cut(benchmark::State& state) {
  run(state, 1u << 30);
}
void BM_CutBudgetQuarter(benchmark::State& state) {
  run(state, uint32_t(std::max<uint64_t>(1, g_scene->bricks / 4)));
}
BENCHMARK(BM_Cut)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CutBudgetQuarter)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s SCENE.toml [--width W --height H] [benchmark flags]\n",
                 argv[0]);
    return 2;
  }
  RenderFlags flags;
  flags.settings_file = argv[1];
  int rest = 1;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--width") == 0) {
      flags.width = std::atoi(argv[i + 1]);
    } else if (std::strcmp(argv[i], "--height") == 0) {
      flags.height = std::atoi(argv[i + 1]);
    } else {
      break;
    }
    rest = i + 1;
  }
  Scene scene;
  const RenderSettings settings = load_render_settings(flags);
  scene.reader = std::make_unique<svx::DatabaseReader>(settings.database);
  scene.summaries = std::make_unique<SummaryStore>(*scene.reader);
  const svx::DatabaseHeader& h = scene.reader->header();
  scene.table = TransferTable(
      resolve_transfer_function(settings.transfer, h, scene.reader->metadata(), settings.database),
      h.value_bits);
  scene.camera = path_camera(settings, 0, h);
  scene.cut = settings.draw.cut;
  // Reads the summaries the cut visits, as the first frame does.
  scene.bricks =
      select_cut(*scene.summaries, h, scene.camera, scene.table, scene.cut).stats.brick_leaves;
  g_scene = &scene;
  argv[rest] = argv[0];
  int n = argc - rest;
  benchmark::Initialize(&n, argv + rest);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
