#include "render/settings_file.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace svx::render {
namespace {

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& what) {
  throw InputError(svx::describe(p.string(), what));
}

Float3 vec3(const toml::node* n, const std::filesystem::path& p, const std::string& key) {
  const toml::array* a = n != nullptr ? n->as_array() : nullptr;
  if (a == nullptr || a->size() != 3)
    fail(p, fmt::format("'{}' must be an array of 3 numbers", key));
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

CameraKey parse_camera(const toml::table& t, const std::filesystem::path& p,
                       const std::string& where) {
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

}  // namespace

void apply_settings_file(const std::filesystem::path& path, RenderSettings& s) {
  toml::table t;
  try {
    t = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("{}: line {}: {}", path.string(), e.source().begin.line, e.description()));
  }
  if (const auto db = t["database"].value<std::string>()) s.database = *db;
  if (const auto* img = t["image"].as_table()) {
    ImageSettings& image = s.image;
    const std::string at = path.string() + ": image.";
    image.width = checked_image_edge((*img)["width"].value_or(int64_t(image.width)), at + "width");
    image.height =
        checked_image_edge((*img)["height"].value_or(int64_t(image.height)), at + "height");
    if (img->contains("background")) {
      const Float3 b = vec3(img->get("background"), path, "image.background");
      image.background = {b.x, b.y, b.z};
    }
  }
  if (const auto* cam = t["camera"].as_table())
    s.camera.keyframes = {parse_camera(*cam, path, "camera")};
  if (const auto* cp = t["camera_path"].as_table()) {
    s.camera.frames = int((*cp)["frames"].value_or(int64_t(30)));
    if (s.camera.frames < 1) fail(path, "camera_path.frames must be ≥ 1");
    const auto* keys = (*cp)["keyframes"].as_array();
    if (keys == nullptr || keys->empty())
      fail(path, "camera_path needs a non-empty 'keyframes' array of tables");
    s.camera.keyframes.clear();
    for (std::size_t i = 0; i < keys->size(); ++i) {
      const auto* k = (*keys)[i].as_table();
      if (k == nullptr) fail(path, "camera_path.keyframes entries must be tables");
      s.camera.keyframes.push_back(
          parse_camera(*k, path, fmt::format("camera_path.keyframes[{}]", i)));
    }
  }
  if (const auto* tf = t["transfer_function"].as_table()) {
    const std::string source = (*tf)["source"].value_or(std::string("inline"));
    if (source != "database") {
      if (source != "inline")
        fail(path, "transfer_function.source must be \"inline\" or \"database\"");
      const std::string where = path.string() + ": transfer_function";
      s.transfer.inline_tf = TransferFunction::from_json(to_json(*tf), where.c_str());
      s.transfer.inline_file = path;
    }
  }
  DrawSettings& d = s.draw;
  if (const auto* l = t["lighting"].as_table()) {
    Lighting& L = d.params.lighting;
    L.ambient = float((*l)["ambient"].value_or(double(L.ambient)));
    L.diffuse = float((*l)["diffuse"].value_or(double(L.diffuse)));
    L.specular = float((*l)["specular"].value_or(double(L.specular)));
    L.shininess = float((*l)["shininess"].value_or(double(L.shininess)));
    if (l->contains("direction"))
      L.light_dir = normalize(vec3(l->get("direction"), path, "lighting.direction"));
    L.fog_density = float((*l)["fog_density"].value_or(double(L.fog_density)));
    if (l->contains("fog_color"))
      L.fog_color = vec3(l->get("fog_color"), path, "lighting.fog_color");
    L.boundary_strength = float((*l)["boundary_strength"].value_or(double(L.boundary_strength)));
  }
  if (const auto* e = t["effects"].as_table()) {
    for (const auto& [k, v] : *e) {
      const uint32_t bit = effect_bit(k.str());
      if (bit == 0)
        fail(path, fmt::format("unknown effect '{}' (known: {})", k.str(), kEffectList));
      if (v.value_or(false)) d.effects |= bit;
    }
  }
  if (const auto* r = t["render"].as_table()) {
    const std::string at = path.string() + ": render.";
    d.cut.pixel_tolerance = checked_tolerance(
        (*r)["pixel_tolerance"].value_or(double(d.cut.pixel_tolerance)), at + "pixel_tolerance");
    if (const auto m = (*r)["reconstruction"].value<std::string>())
      d.mode = parse_mode_or_auto(*m, path.string() + ": render.reconstruction");
    if (const auto* level = (*r)["level"].as_integer()) {
      if (level->get() < 0 || level->get() > 31)
        fail(path, "render.level must be an octree depth 0..31");
      d.level = int(level->get());
    } else if ((*r)["level"]) {
      fail(path, "render.level must be an integer (an octree depth, 0 = root)");
    }
    d.params.step_cells =
        checked_step((*r)["step"].value_or(double(d.params.step_cells)), at + "step");
    d.params.opacity_cutoff = checked_early_termination(
        (*r)["early_termination"].value_or(double(d.params.opacity_cutoff)),
        at + "early_termination");
    s.renderer.cache_bytes = checked_cache_bytes(
        (*r)["cache_mb"].value_or(int64_t(s.renderer.cache_bytes >> 20)), at + "cache_mb");
    d.wait_complete = (*r)["wait_complete"].value_or(d.wait_complete);
  }
}

RenderSettings load_settings_file(const std::filesystem::path& path) {
  RenderSettings s;
  apply_settings_file(path, s);
  return s;
}

}  // namespace svx::render
