// `svx synth`: writes an analytic scene (a scene file or a built-in preset) as an NRRD volume
// plus its exact description, the ground truth of the accuracy study.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.h"
#include "core/error.h"
#include "synth/presets.h"
#include "synth/scene_file.h"
#include "synth/volume_generator.h"

namespace svx::app {
namespace {

struct SynthOptions {
  std::string scene_path;
  std::string preset;
  std::string dims;
  std::string kind = "label";
  std::string type = "u8";
  std::string output;
  double slab_mib = 64.0;
  int threads = 0;
};

// "X" (a cube) or "X,Y,Z".
Index3 parse_dims(const std::string& text) {
  std::vector<int64_t> values;
  bool ok = true;
  std::size_t begin = 0;
  while (ok) {
    const std::size_t comma = std::min(text.find(',', begin), text.size());
    int64_t v = 0;
    const char* first = text.data() + begin;
    const char* last = text.data() + comma;
    const auto [next, ec] = std::from_chars(first, last, v);
    ok = ec == std::errc{} && next == last && v >= 1;
    values.push_back(v);
    if (comma == text.size()) break;
    begin = comma + 1;
  }
  if (!ok || (values.size() != 1 && values.size() != 3)) {
    throw InputError(fmt::format(
        "--dims: expected one positive integer (a cube) or three separated by commas, got '{}'",
        text));
  }
  if (values.size() == 1) return {values[0], values[0], values[0]};
  return {values[0], values[1], values[2]};
}

void run(const SynthOptions& o) {
  synth::Scene scene;
  std::string source;
  if (!o.scene_path.empty()) {
    scene = synth::load_scene(o.scene_path);
    source = o.scene_path;
  } else {
    const ValueKind kind = parse_value_kind(o.kind, "--kind");
    const VoxelType type = parse_sample_type(o.type, "--type");
    scene = synth::make_preset(o.preset, parse_dims(o.dims), kind, type);
    source = "preset " + o.preset;
  }
  if (!(o.slab_mib > 0.0) || o.slab_mib > 1048576.0) {
    throw InputError(
        fmt::format("--slab-mib: expected a size in (0, 1048576], got {}", o.slab_mib));
  }

  synth::GenerateOptions options;
  options.slab_bytes = static_cast<std::size_t>(o.slab_mib * 1048576.0);
  options.threads = o.threads;
  const synth::GenerateResult r = synth::generate_volume(scene, o.output, options);

  const double voxels = static_cast<double>(scene.dims.product());
  fmt::print("svx synth: {} -> {}\n", source, r.nhdr_path);
  fmt::print("  {}x{}x{} {} {}, {} shapes\n", scene.dims.x, scene.dims.y, scene.dims.z,
             voxel_type_name(scene.type), value_kind_name(scene.kind), scene.shapes.size());
  fmt::print("  {} bytes in {} slabs to {} (ground truth {})\n", r.bytes, r.slabs, r.raw_path,
             r.scene_path);
  fmt::print("  {:.3f} s, {:.1f} Mvoxel/s\n", r.seconds,
             r.seconds > 0.0 ? voxels / r.seconds * 1e-6 : 0.0);
}

}  // namespace

void register_synth_command(CLI::App& app) {
  auto options = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Generate an analytic scene as an NRRD volume plus its exact scene file");

  std::string preset_help = "Built-in scene instead of a scene file:";
  for (const synth::PresetInfo& p : synth::presets()) {
    preset_help += fmt::format("\n  {}: {}", p.name, p.description);
  }
  CLI::Option* scene = cmd->add_option("scene", options->scene_path, "Scene file (TOML)");
  CLI::Option* preset = cmd->add_option("--preset", options->preset, preset_help);
  CLI::Option* dims =
      cmd->add_option("--dims", options->dims, "Preset volume size: X (cube) or X,Y,Z");
  CLI::Option* kind = cmd->add_option("--kind", options->kind, "Preset values: label|intensity")
                          ->capture_default_str();
  CLI::Option* type =
      cmd->add_option("--type", options->type, "Preset samples: u8|u16")->capture_default_str();
  cmd->add_option("-o,--output", options->output,
                  "Output header OUT.nhdr (writes OUT.raw and "
                  "OUT.scene.toml beside it)")
      ->required();
  cmd->add_option("--slab-mib", options->slab_mib, "Memory budget of one slab, MiB")
      ->capture_default_str();
  cmd->add_option("--threads", options->threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);

  scene->excludes(preset);
  preset->excludes(scene);
  dims->needs(preset);
  kind->needs(preset);
  type->needs(preset);
  preset->needs(dims);
  cmd->callback([options, scene, preset] {
    if (scene->count() == 0 && preset->count() == 0) {
      throw CLI::ValidationError("svx synth", "give a scene file or --preset NAME --dims ...");
    }
    run(*options);
  });
}

}  // namespace svx::app
