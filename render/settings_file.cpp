#include "render/settings_file.h"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/toml_fields.h"

namespace svx::render {
namespace {

Float3 vec3(const TomlFields& f, const toml::node& n, const std::string& key) {
  const auto v = f.numbers3(n, "", key);
  return {float(v[0]), float(v[1]), float(v[2])};
}

// The sub-table KEY of T, or nullptr when T has none; anything else under KEY is refused.
const toml::table* table_at(const TomlFields& f, const toml::table& t, std::string_view key,
                            std::string_view name) {
  const toml::node* n = t.get(key);
  if (n != nullptr && !n->is_table()) f.fail(*n, "", fmt::format("'{}' must be a table", name));
  return n != nullptr ? n->as_table() : nullptr;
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

CameraKey parse_camera(const TomlFields& f, const toml::table& t, const std::string& where) {
  f.reject_unknown_keys(t, where, {"fov", "up", "orbit", "position", "look_at"});
  CameraKey c;
  if (f.optional(t, where, "fov", c.fov) && !(c.fov > 0.0f && c.fov < 179.0f))
    f.fail(*t.get("fov"), where, "'fov' must be in (0, 179) degrees");
  if (const toml::node* n = t.get("up")) c.up = vec3(f, *n, where + ".up");
  if (const toml::table* o = table_at(f, t, "orbit", where + ".orbit")) {
    const std::string at = where + ".orbit";
    f.reject_unknown_keys(*o, at, {"azimuth", "elevation", "distance", "target"});
    c.orbit = true;
    f.optional(*o, at, "azimuth", c.azimuth);
    f.optional(*o, at, "elevation", c.elevation);
    if (f.optional(*o, at, "distance", c.distance) && !(c.distance > 0.0f))
      f.fail(*o->get("distance"), at, "'distance' must be positive");
    if (const toml::node* n = o->get("target")) c.target = vec3(f, *n, at + ".target");
    return c;
  }
  if (!t.contains("position") || !t.contains("look_at"))
    f.fail(t.source(), where, "needs 'position' and 'look_at' (or an [orbit] table)");
  c.position = vec3(f, *t.get("position"), where + ".position");
  c.look_at = vec3(f, *t.get("look_at"), where + ".look_at");
  return c;
}

}  // namespace

void apply_settings_file(const std::filesystem::path& path, RenderSettings& s) {
  const TomlFields f{path.string()};
  const toml::table t = f.parse_file();
  f.reject_unknown_keys(t, "",
                        {"database", "image", "camera", "camera_path", "transfer_function",
                         "lighting", "effects", "render"});
  if (std::string db; f.optional(t, "", "database", db, "a database path string")) s.database = db;
  // "FILE:LINE:COLUMN: TABLE.KEY": what a range check names when it refuses a value.
  auto at = [&](const toml::table& table, const char* key, const char* name) {
    return f.where(*table.get(key)) + ": " + name;
  };
  if (const toml::table* img = table_at(f, t, "image", "image")) {
    f.reject_unknown_keys(*img, "[image]", {"width", "height", "background"});
    ImageSettings& image = s.image;
    int64_t edge = 0;
    if (f.optional(*img, "[image]", "width", edge))
      image.width = checked_image_edge(edge, at(*img, "width", "image.width"));
    if (f.optional(*img, "[image]", "height", edge))
      image.height = checked_image_edge(edge, at(*img, "height", "image.height"));
    if (const toml::node* n = img->get("background")) {
      const Float3 b = vec3(f, *n, "image.background");
      image.background = {b.x, b.y, b.z};
    }
  }
  if (const toml::table* cam = table_at(f, t, "camera", "camera"))
    s.camera.keyframes = {parse_camera(f, *cam, "camera")};
  if (const toml::table* cp = table_at(f, t, "camera_path", "camera_path")) {
    f.reject_unknown_keys(*cp, "[camera_path]", {"frames", "keyframes"});
    s.camera.frames = 30;
    f.optional(*cp, "[camera_path]", "frames", s.camera.frames, 1);
    const auto* keys = (*cp)["keyframes"].as_array();
    if (keys == nullptr || keys->empty())
      f.fail(cp->source(), "[camera_path]", "needs a non-empty 'keyframes' array of tables");
    s.camera.keyframes.clear();
    for (std::size_t i = 0; i < keys->size(); ++i) {
      const auto* k = (*keys)[i].as_table();
      if (k == nullptr) f.fail((*keys)[i], "[camera_path]", "'keyframes' entries must be tables");
      s.camera.keyframes.push_back(
          parse_camera(f, *k, fmt::format("camera_path.keyframes[{}]", i)));
    }
  }
  if (const toml::table* tf = table_at(f, t, "transfer_function", "transfer_function")) {
    std::string source = "inline";
    f.optional(*tf, "[transfer_function]", "source", source, "\"inline\" or \"database\"");
    if (source != "database") {
      if (source != "inline")
        f.fail(*tf->get("source"), "[transfer_function]",
               "'source' must be \"inline\" or \"database\"");
      const std::string where = path.string() + ": transfer_function";
      nlohmann::json j = to_json(*tf);
      j.erase("source");  // the scene's key, not the transfer function's
      s.transfer.inline_tf = TransferFunction::from_json(j, where.c_str());
      s.transfer.inline_file = path;
    }
  }
  DrawSettings& d = s.draw;
  if (const toml::table* l = table_at(f, t, "lighting", "lighting")) {
    const char* ctx = "[lighting]";
    f.reject_unknown_keys(*l, ctx,
                          {"ambient", "diffuse", "specular", "shininess", "direction",
                           "fog_density", "fog_color", "boundary_strength"});
    Lighting& L = d.params.lighting;
    f.optional(*l, ctx, "ambient", L.ambient);
    f.optional(*l, ctx, "diffuse", L.diffuse);
    f.optional(*l, ctx, "specular", L.specular);
    f.optional(*l, ctx, "shininess", L.shininess);
    if (const toml::node* n = l->get("direction"))
      L.light_dir = normalize(vec3(f, *n, "lighting.direction"));
    f.optional(*l, ctx, "fog_density", L.fog_density);
    if (const toml::node* n = l->get("fog_color")) L.fog_color = vec3(f, *n, "lighting.fog_color");
    f.optional(*l, ctx, "boundary_strength", L.boundary_strength);
  }
  if (const toml::table* e = table_at(f, t, "effects", "effects")) {
    for (const auto& [k, v] : *e) {
      const uint32_t bit = effect_bit(k.str());
      if (bit == 0)
        f.fail(k.source(), "[effects]",
               fmt::format("unknown effect '{}' (known: {})", k.str(), kEffectList));
      if (f.boolean(v, "[effects]", k.str())) d.effects |= bit;
    }
  }
  if (const toml::table* r = table_at(f, t, "render", "render")) {
    const char* ctx = "[render]";
    f.reject_unknown_keys(*r, ctx,
                          {"pixel_tolerance", "reconstruction", "level", "step",
                           "early_termination", "cache_mb", "wait_complete", "upload_budget_ms"});
    double number = 0.0;
    if (f.optional(*r, ctx, "pixel_tolerance", number))
      d.cut.pixel_tolerance =
          checked_tolerance(number, at(*r, "pixel_tolerance", "render.pixel_tolerance"));
    if (std::string m; f.optional(*r, ctx, "reconstruction", m, "a reconstruction name"))
      d.mode = parse_mode_or_auto(m, at(*r, "reconstruction", "render.reconstruction"));
    if (int level = 0; f.optional(*r, ctx, "level", level, 0, 31)) d.level = level;
    if (f.optional(*r, ctx, "step", number))
      d.params.step_cells = checked_step(number, at(*r, "step", "render.step"));
    if (f.optional(*r, ctx, "early_termination", number))
      d.params.opacity_cutoff = checked_early_termination(
          number, at(*r, "early_termination", "render.early_termination"));
    if (int64_t mib = 0; f.optional(*r, ctx, "cache_mb", mib))
      s.renderer.cache_bytes = checked_cache_bytes(mib, at(*r, "cache_mb", "render.cache_mb"));
    f.optional(*r, ctx, "wait_complete", d.wait_complete);
    if (f.optional(*r, ctx, "upload_budget_ms", number))
      d.upload_budget_ms =
          checked_upload_budget(number, at(*r, "upload_budget_ms", "render.upload_budget_ms"));
  }
}
RenderSettings load_settings_file(const std::filesystem::path& path) {
  RenderSettings s;
  apply_settings_file(path, s);
  return s;
}

}  // namespace svx::render
