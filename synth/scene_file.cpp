#include "synth/scene_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/toml_fields.h"

namespace svx::synth {
namespace {

// Scene values out of TOML nodes (core/toml_fields.h); failures read
// "FILE:LINE:COLUMN: context: what".
Vec3 vec3(const TomlFields& r, const toml::node& node, const std::string& context,
          std::string_view key) {
  const auto v = r.numbers3(node, context, key);
  return {v[0], v[1], v[2]};
}

void read_volume(const TomlFields& r, const toml::table& t, Scene& scene) {
  const std::string context = "[volume]";
  r.reject_unknown_keys(t, context,
                        {"dims", "kind", "type", "background", "smooth_width", "noise_sigma",
                         "seed", "spacing", "background_gradient"});

  const toml::node& dims = r.required(t, context, "dims");
  const toml::array* array = dims.as_array();
  if (array == nullptr || array->size() != 3) {
    r.fail(dims.source(), context, "'dims' must be an array of three positive integers");
  }
  for (int axis = 0; axis < 3; ++axis) {
    const toml::node& d = (*array)[static_cast<std::size_t>(axis)];
    const int64_t n = r.integer(d, context, "dims");
    if (n < 1) r.fail(d.source(), context, "'dims' must be an array of three positive integers");
    scene.dims[axis] = n;
  }

  if (const toml::node* n = t.get("kind")) {
    try {
      scene.kind = parse_value_kind(r.string(*n, context, "kind"), "'kind'");
    } catch (const InputError& e) {
      r.fail(n->source(), context, e.what());
    }
  }
  if (const toml::node* n = t.get("type")) {
    try {
      scene.type = parse_sample_type(r.string(*n, context, "type"), "'type' =");
    } catch (const InputError& e) {
      r.fail(n->source(), context, e.what());
    }
  }
  if (const toml::node* n = t.get("background")) {
    scene.background = r.number(*n, context, "background");
  }
  if (const toml::node* n = t.get("smooth_width")) {
    scene.smooth_width = r.number(*n, context, "smooth_width");
  }
  if (const toml::node* n = t.get("noise_sigma")) {
    scene.noise_sigma = r.number(*n, context, "noise_sigma");
  }
  if (const toml::node* n = t.get("spacing")) scene.spacing = vec3(r, *n, context, "spacing");
  if (const toml::node* n = t.get("background_gradient")) {
    scene.background_gradient = vec3(r, *n, context, "background_gradient");
  }
  if (const toml::node* n = t.get("seed")) {
    const int64_t seed = r.integer(*n, context, "seed");
    if (seed < 0) r.fail(n->source(), context, "'seed' must be a non-negative integer");
    scene.seed = static_cast<uint64_t>(seed);
  }
}

SceneShape read_shape(const TomlFields& r, const toml::table& t, const std::string& context) {
  const std::string type = r.string(r.required(t, context, "type"), context, "type");
  auto num = [&](std::string_view key) {
    return r.number(r.required(t, context, key), context, key);
  };
  auto num_or = [&](std::string_view key, double fallback) {
    const toml::node* n = t.get(key);
    return n == nullptr ? fallback : r.number(*n, context, key);
  };
  auto vec = [&](std::string_view key) {
    return vec3(r, r.required(t, context, key), context, key);
  };
  // A zero direction has no normalisation; say so at the key rather than as "not unit".
  auto direction = [&](std::string_view key, Vec3 v) {
    if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && dot(v, v) == 0.0) {
      r.fail(t.get(key) != nullptr ? t.get(key)->source() : t.source(), context,
             fmt::format("'{}' must be a non-zero vector", key));
    }
    return normalized(v);
  };

  SceneShape result;
  if (type == "sphere") {
    r.reject_unknown_keys(t, context, {"type", "value", "gradient", "center", "radius"});
    result.shape = Sphere{vec("center"), num("radius")};
  } else if (type == "box") {
    r.reject_unknown_keys(t, context, {"type", "value", "gradient", "min", "max"});
    result.shape = Box{vec("min"), vec("max")};
  } else if (type == "slab") {
    r.reject_unknown_keys(t, context,
                          {"type", "value", "gradient", "normal", "offset", "thickness"});
    result.shape =
        Slab{direction("normal", vec("normal")), num("offset"), num_or("thickness", 1.0)};
  } else if (type == "torus") {
    r.reject_unknown_keys(
        t, context,
        {"type", "value", "gradient", "center", "axis", "major_radius", "minor_radius"});
    const Vec3 axis =
        t.get("axis") == nullptr ? Vec3{0.0, 0.0, 1.0} : direction("axis", vec("axis"));
    result.shape = Torus{vec("center"), axis, num("major_radius"), num("minor_radius")};
  } else if (type == "shell") {
    r.reject_unknown_keys(t, context,
                          {"type", "value", "gradient", "center", "radius", "thickness"});
    result.shape = Shell{vec("center"), num("radius"), num_or("thickness", 1.0)};
  } else {
    r.fail(t.get("type")->source(), context,
           fmt::format("unknown shape type \"{}\" (expected sphere, box, slab, torus or shell)",
                       type));
  }
  result.value = num_or("value", 1.0);
  if (const toml::node* n = t.get("gradient")) result.gradient = vec3(r, *n, context, "gradient");
  return result;
}

// Shortest text that reads back as the same double, always with a '.' or exponent so TOML
// keeps it a float.
std::string format_double(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// Integral values are written as TOML integers (labels read naturally), others as floats.
std::string format_value(double v) {
  if (v == std::floor(v) && std::abs(v) < 9007199254740992.0) {
    return fmt::format("{}", static_cast<int64_t>(v));
  }
  return format_double(v);
}

std::string format_vec3(Vec3 v) {
  return fmt::format("[{}, {}, {}]", format_double(v.x), format_double(v.y), format_double(v.z));
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source_name) {
  const TomlFields r{source_name};
  const toml::table root = r.parse(text);
  r.reject_unknown_keys(root, "", {"volume", "shape"});

  Scene scene;
  const toml::node* volume = root.get("volume");
  if (volume == nullptr || !volume->is_table()) {
    r.fail(volume != nullptr ? volume->source() : root.source(), "",
           "expected a [volume] table with at least 'dims'");
  }
  read_volume(r, *volume->as_table(), scene);

  std::vector<const toml::table*> shape_tables;
  if (const toml::node* shapes = root.get("shape")) {
    const toml::array* array = shapes->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      r.fail(shapes->source(), "", "'shape' must be a list of [[shape]] tables");
    }
    for (const toml::node& node : *array) {
      const std::string context = fmt::format("shape {}", shape_tables.size() + 1);
      shape_tables.push_back(node.as_table());
      scene.shapes.push_back(read_shape(r, *node.as_table(), context));
    }
  }

  // Range and geometry rules live in Scene::check() (presets obey them too); point the user
  // at the key that broke one.
  if (const auto problem = scene.check()) {
    const toml::table& table = problem->shape < 0
                                   ? *volume->as_table()
                                   : *shape_tables[static_cast<std::size_t>(problem->shape)];
    const toml::node* node = table.get(problem->key);
    const std::string context =
        problem->shape < 0 ? "[volume]" : fmt::format("shape {}", problem->shape + 1);
    r.fail(node != nullptr ? node->source() : table.source(), context, problem->message);
  }
  return scene;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(describe_errno(path, "cannot open scene file", errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(describe_errno(path, "cannot read scene file", errno));
  return parse_scene(text.str(), path);
}

std::string format_scene(const Scene& scene) {
  scene.validate("scene");
  std::string out;
  out +=
      "# svx synthetic scene: the exact ground truth of the volume beside it (docs/SCENES.md).\n"
      "# World units are voxels: voxel (i,j,k) has its centre at (i+0.5, j+0.5, k+0.5) and the\n"
      "# volume spans [0, dims]. Shapes are closed solids painted in order: a later shape\n"
      "# overrides earlier ones wherever it contains the sample point.\n\n";
  out += "[volume]\n";
  out += fmt::format("dims = [{}, {}, {}]\n", scene.dims.x, scene.dims.y, scene.dims.z);
  out += fmt::format("kind = \"{}\"\n", value_kind_name(scene.kind));
  out += fmt::format("type = \"{}\"\n", voxel_type_name(scene.type));
  out += fmt::format("background = {}\n", format_value(scene.background));
  out += fmt::format("smooth_width = {}\n", format_double(scene.smooth_width));
  out += fmt::format("noise_sigma = {}\n", format_double(scene.noise_sigma));
  out += fmt::format("seed = {}\n", scene.seed);
  if (!scene.unit_spacing()) out += fmt::format("spacing = {}\n", format_vec3(scene.spacing));
  if (scene.background_gradient != Vec3{}) {
    out += fmt::format("background_gradient = {}\n", format_vec3(scene.background_gradient));
  }

  for (const SceneShape& s : scene.shapes) {
    out += fmt::format("\n[[shape]]\ntype = \"{}\"\n", shape_type_name(s.shape));
    if (const auto* sphere = std::get_if<Sphere>(&s.shape)) {
      out += fmt::format("center = {}\nradius = {}\n", format_vec3(sphere->center),
                         format_double(sphere->radius));
    } else if (const auto* box = std::get_if<Box>(&s.shape)) {
      out += fmt::format("min = {}\nmax = {}\n", format_vec3(box->min), format_vec3(box->max));
    } else if (const auto* slab = std::get_if<Slab>(&s.shape)) {
      out += fmt::format("normal = {}\noffset = {}\nthickness = {}\n", format_vec3(slab->normal),
                         format_double(slab->offset), format_double(slab->thickness));
    } else if (const auto* torus = std::get_if<Torus>(&s.shape)) {
      out += fmt::format("center = {}\naxis = {}\nmajor_radius = {}\nminor_radius = {}\n",
                         format_vec3(torus->center), format_vec3(torus->axis),
                         format_double(torus->major_radius), format_double(torus->minor_radius));
    } else if (const auto* shell = std::get_if<Shell>(&s.shape)) {
      out += fmt::format("center = {}\nradius = {}\nthickness = {}\n", format_vec3(shell->center),
                         format_double(shell->radius), format_double(shell->thickness));
    }
    out += fmt::format("value = {}\n", format_value(s.value));
    if (s.gradient != Vec3{}) out += fmt::format("gradient = {}\n", format_vec3(s.gradient));
  }
  return out;
}

void save_scene(const Scene& scene, const std::string& path) {
  const std::string text = format_scene(scene);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) throw IoError(describe_errno(path, "cannot create scene file", errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const int write_errno = errno;
  if (std::fclose(file) != 0 || !written) {
    throw IoError(describe_errno(path, "cannot write scene file", written ? errno : write_errno));
  }
}

}  // namespace svx::synth
