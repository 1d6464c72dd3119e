#include "render/scene_file.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <toml++/toml.h>

#include "core/error.h"

namespace svx::render {
namespace {

struct EffectName {
  const char* name;
  uint32_t bit;
};
constexpr EffectName kEffectNames[] = {
    {"shading", kShading}, {"specular", kSpecular}, {"fog", kFog}, {"boundary", kBoundary}};

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& what) {
  throw InputError(describe(p.string(), what));
}

Float3 vec3(const toml::node* n, const std::filesystem::path& p, const std::string& key) {
  const toml::array* a = n != nullptr ? n->as_array() : nullptr;
  if (a == nullptr || a->size() != 3) fail(p, fmt::format("'{}' must be an array of 3 numbers", key));
  Float3 v;
  for (int i = 0; i < 3; ++i) {
    const auto d = (*a)[std::size_t(i)].value<double>();
    if (!d) fail(p, fmt::format("'{}' must be an array of 3 numbers", key));
    v[i] = float(*d);
  }
  return v;
}

// TOML → JSON for the transfer function, so both sources share one parser.
nlohmann::json to_json(const toml::node& n) {
  if (const auto* t = n.as_table()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : *t) j[std::string(k.str())] = to_json(v);
    return j;
  }
  if (const auto* a = n.as_array()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& v : *a) j.push_back(to_json(v));
    return j;
  }
  if (const auto* v = n.as_integer()) return v->get();
  if (const auto* v = n.as_floating_point()) return v->get();
  if (const auto* v = n.as_boolean()) return v->get();
  if (const auto* v = n.as_string()) return v->get();
  return nullptr;
}

CameraKey parse_camera(const toml::table& t, const std::filesystem::path& p, const std::string& where) {
  CameraKey c;
  c.fov = float(t["fov"].value_or(40.0));
  if (!(c.fov > 0.0f && c.fov < 179.0f)) fail(p, where + ".fov must be in (0, 179) degrees");
  if (t.contains("up")) c.up = vec3(t.get("up"), p, where + ".up");
  if (const auto* o = t["orbit"].as_table()) {
    c.orbit = true;
    c.azimuth = float((*o)["azimuth"].value_or(30.0));
    c.elevation = float((*o)["elevation"].value_or(20.0));
    c.distance = float((*o)["distance"].value_or(1.2));
    if (o->contains("target")) c.target = vec3(o->get("target"), p, where + ".orbit.target");
    if (!(c.distance > 0.0f)) fail(p, where + ".orbit.distance must be positive");
    return c;
  }
  if (!t.contains("position") || !t.contains("look_at"))
    fail(p, where + " needs 'position' and 'look_at' (or an [orbit] table)");
  c.position = vec3(t.get("position"), p, where + ".position");
  c.look_at = vec3(t.get("look_at"), p, where + ".look_at");
  return c;
}

CameraView resolve(const CameraKey& c, const DatabaseHeader& h, int width, int height) {
  if (!c.orbit) return make_camera(c.position, c.look_at, c.up, c.fov, width, height);
  const Float3 extent{float(double(h.dims.x) * h.spacing[0]), float(double(h.dims.y) * h.spacing[1]),
                      float(double(h.dims.z) * h.spacing[2])};
  const Float3 target = c.target.value_or(extent * 0.5f);
  const float r = c.distance * length(extent);
  const float az = c.azimuth * 3.14159265f / 180.0f, el = c.elevation * 3.14159265f / 180.0f;
  const Float3 eye = target + Float3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)} * r;
  return make_camera(eye, target, c.up, c.fov, width, height);
}

}  // namespace

uint32_t parse_effects(const std::string& list) {
  uint32_t bits = 0;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty() || item == "none") continue;
    bool found = false;
    for (const auto& e : kEffectNames)
      if (item == e.name) {
        bits |= e.bit;
        found = true;
      }
    if (!found)
      throw InputError(fmt::format("unknown effect '{}' (known: shading, specular, fog, boundary)", item));
  }
  return bits;
}

std::string effects_name(uint32_t effects) {
  std::string s;
  for (const auto& e : kEffectNames)
    if ((effects & e.bit) != 0) {
      if (!s.empty()) s.push_back(',');
      s.append(e.name);
    }
  return s.empty() ? "none" : s;
}

std::optional<Mode> parse_mode(const std::string& name) {
  if (name == "split") return Mode::kSplit;
  if (name == "nearest") return Mode::kNearest;
  if (name == "linear" || name == "trilinear") return Mode::kTrilinear;
  return std::nullopt;
}

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kSplit: return "split";
    case Mode::kNearest: return "nearest";
    case Mode::kTrilinear: return "trilinear";
  }
  return "?";
}

SceneSpec load_scene(const std::filesystem::path& path) {
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: line {}: {}", path.string(), e.source().begin.line, e.description()));
  }
  SceneSpec s;
  if (const auto db = t["database"].value<std::string>()) s.database = *db;
  if (const auto* img = t["image"].as_table()) {
    s.width = int((*img)["width"].value_or(int64_t(800)));
    s.height = int((*img)["height"].value_or(int64_t(600)));
    if (img->contains("background")) {
      const Float3 b = vec3(img->get("background"), path, "image.background");
      s.background = {b.x, b.y, b.z};
    }
    if (s.width < 1 || s.height < 1 || s.width > 32768 || s.height > 32768)
      fail(path, "image.width and image.height must be 1..32768");
  }
  if (const auto* cam = t["camera"].as_table()) s.keyframes.push_back(parse_camera(*cam, path, "camera"));
  if (const auto* cp = t["camera_path"].as_table()) {
    s.frames = int((*cp)["frames"].value_or(int64_t(30)));
    if (s.frames < 1) fail(path, "camera_path.frames must be ≥ 1");
    const auto* keys = (*cp)["keyframes"].as_array();
    if (keys == nullptr || keys->empty()) fail(path, "camera_path needs a non-empty 'keyframes' array of tables");
    s.keyframes.clear();
    for (std::size_t i = 0; i < keys->size(); ++i) {
      const auto* k = (*keys)[i].as_table();
      if (k == nullptr) fail(path, "camera_path.keyframes entries must be tables");
      s.keyframes.push_back(parse_camera(*k, path, fmt::format("camera_path.keyframes[{}]", i)));
    }
  }
  if (s.keyframes.empty()) {
    CameraKey orbit;
    orbit.orbit = true;
    s.keyframes.push_back(orbit);
  }
  if (const auto* tf = t["transfer_function"].as_table()) {
    const std::string source = (*tf)["source"].value_or(std::string("inline"));
    if (source != "database") {
      if (source != "inline") fail(path, "transfer_function.source must be \"inline\" or \"database\"");
      const std::string where = path.string() + ": transfer_function";
      s.transfer = TransferFunction::from_json(to_json(*tf), where.c_str());
    }
  }
  if (const auto* l = t["lighting"].as_table()) {
    Lighting& L = s.lighting;
    L.ambient = float((*l)["ambient"].value_or(double(L.ambient)));
    L.diffuse = float((*l)["diffuse"].value_or(double(L.diffuse)));
    L.specular = float((*l)["specular"].value_or(double(L.specular)));
    L.shininess = float((*l)["shininess"].value_or(double(L.shininess)));
    if (l->contains("direction")) L.light_dir = normalize(vec3(l->get("direction"), path, "lighting.direction"));
    L.fog_density = float((*l)["fog_density"].value_or(double(L.fog_density)));
    if (l->contains("fog_color")) L.fog_color = vec3(l->get("fog_color"), path, "lighting.fog_color");
    L.boundary_strength = float((*l)["boundary_strength"].value_or(double(L.boundary_strength)));
  }
  if (const auto* e = t["effects"].as_table()) {
    for (const auto& name : kEffectNames)
      if ((*e)[name.name].value_or(false)) s.effects |= name.bit;
    for (const auto& [k, v] : *e) {
      bool known = false;
      for (const auto& name : kEffectNames) known = known || k.str() == name.name;
      if (!known) fail(path, fmt::format("unknown effect '{}' (known: shading, specular, fog, boundary)", k.str()));
    }
  }
  if (const auto* r = t["render"].as_table()) {
    s.pixel_tolerance = float((*r)["pixel_tolerance"].value_or(1.0));
    if (!(s.pixel_tolerance > 0.0f)) fail(path, "render.pixel_tolerance must be positive");
    if (const auto m = (*r)["reconstruction"].value<std::string>()) {
      if (*m != "auto") {
        s.mode = parse_mode(*m);
        if (!s.mode) fail(path, "render.reconstruction must be auto, split, nearest or linear");
      }
    }
    if (const auto* level = (*r)["level"].as_integer()) {
      if (level->get() < 0 || level->get() > 31) fail(path, "render.level must be an octree depth 0..31");
      s.level = int(level->get());
    } else if ((*r)["level"]) {
      fail(path, "render.level must be an integer (an octree depth, 0 = root)");
    }
    s.step_cells = float((*r)["step"].value_or(0.5));
    s.opacity_cutoff = float((*r)["early_termination"].value_or(0.99));
    s.cache_bytes = uint64_t((*r)["cache_mb"].value_or(int64_t(1024))) << 20;
    s.wait_complete = (*r)["wait_complete"].value_or(true);
  }
  return s;
}

CameraView scene_camera(const SceneSpec& s, int frame, const DatabaseHeader& h) {
  if (s.keyframes.size() == 1 || s.frames <= 1) return resolve(s.keyframes.front(), h, s.width, s.height);
  // Linear interpolation of the resolved eye and look-at between consecutive keyframes.
  const float u = float(frame) / float(s.frames - 1) * float(s.keyframes.size() - 1);
  const std::size_t i = std::min(std::size_t(u), s.keyframes.size() - 2);
  const float f = u - float(i);
  const CameraView a = resolve(s.keyframes[i], h, s.width, s.height);
  const CameraView b = resolve(s.keyframes[i + 1], h, s.width, s.height);
  const Float3 eye = a.eye + (b.eye - a.eye) * f;
  const Float3 fwd = normalize(a.forward + (b.forward - a.forward) * f);
  const float fov = s.keyframes[i].fov + (s.keyframes[i + 1].fov - s.keyframes[i].fov) * f;
  return make_camera(eye, eye + fwd, s.keyframes[i].up, fov, s.width, s.height);
}

}  // namespace svx::render
