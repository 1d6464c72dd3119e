// The cost of each effect (ARCHITECTURE §4: "an unused effect costs nothing, and the cost of each
// effect is measured"), CPU backend. One synthetic split database (intersecting labels: box,
// spheres, torus, slab, shell; 128³, N = 2, S = 16) is written once; each benchmark renders the
// same 320×240 view at pixel tolerance 1 with one effect set, bricks already resident, so the
// time is the ray casting alone. Compare every row against `none`.
//
//   build-render/render/svx_render_effects_bench [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

#include "merge/octree_builder.h"
#include "render/render_names.h"
#include "render/renderer.h"
#include "synth/presets.h"
#include "synth/volume_generator.h"

namespace {

namespace fs = std::filesystem;
using namespace svx::render;

struct Fixture {
  fs::path dir;
  std::unique_ptr<Renderer> renderer;
  FrameSettings settings;

  Fixture() {
    dir = fs::temp_directory_path() / ("svx-effects-bench-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const svx::synth::Scene scene =
        svx::synth::make_preset("intersecting", {128, 128, 128}, svx::ValueKind::kLabel);
    svx::synth::GenerateOptions go;
    go.sync = false;
    const auto gen = svx::synth::generate_volume(scene, (dir / "v.nhdr").string(), go);
    const auto reader = svx::open_volume(gen.nhdr_path);
    svx::BuildConfig c;
    c.value_kind = svx::ValueKind::kLabel;
    c.brick_size = 16;
    {
      svx::DatabaseWriter w(dir / "v.svxdb", svx::make_database_header(reader->info(), c), true);
      svx::build_octree(*reader, c, w);
      w.commit();
    }
    renderer = std::make_unique<Renderer>(dir / "v.svxdb", RendererOptions{});
    TransferFunction tf;
    tf.kind = svx::ValueKind::kLabel;
    const float colours[6][3] = {{1, 0.3f, 0.2f}, {0.2f, 0.8f, 0.3f}, {0.2f, 0.4f, 1},
                                 {1, 0.9f, 0.2f}, {0.8f, 0.3f, 0.9f}, {0.3f, 0.9f, 0.9f}};
    for (uint32_t l = 1; l <= 6; ++l)
      tf.labels.push_back(
          {l, {colours[l - 1][0], colours[l - 1][1], colours[l - 1][2]}, 0.15f, true});
    renderer->set_transfer_function(tf);
    settings.camera = make_camera({-110, -90, 230}, {64, 64, 64}, {0, 0, 1}, 35, 320, 240);
    settings.cut.pixel_tolerance = 1.0f;
    settings.count_steps = false;
    std::vector<Rgba> img;
    renderer->render(settings, img);  // brings every brick of the cut in
  }
  ~Fixture() {
    renderer.reset();
    fs::remove_all(dir);
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_Effects(benchmark::State& state) {
  Fixture& f = fixture();
  FrameSettings s = f.settings;
  s.effects = uint32_t(state.range(0));
  state.SetLabel(effects_name(s.effects));
  std::vector<Rgba> img;
  for (auto _ : state) {
    f.renderer->render(s, img);
    benchmark::DoNotOptimize(img.data());
  }
  state.counters["Mrays/s"] = benchmark::Counter(double(s.camera.width) * s.camera.height * 1e-6,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Effects)
    ->Arg(0)
    ->Arg(kShading)
    ->Arg(kSpecular)
    ->Arg(kShading | kSpecular)
    ->Arg(kFog)
    ->Arg(kBoundary)
    ->Arg(kShading | kSpecular | kFog | kBoundary)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
