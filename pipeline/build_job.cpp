#include "pipeline/build_job.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include "core/error.h"
#include "core/split_names.h"

namespace svx {
namespace {

std::string where(const std::filesystem::path& file, const toml::node& node) {
  const auto& src = node.source();
  return fmt::format("{}:{}:{}", file.string(), src.begin.line, src.begin.column);
}

template <typename T>
T required(const std::filesystem::path& file, const toml::node& node, const char* key,
           const char* expected) {
  // Integers from integer nodes only: toml++ converts a float node to an integer without a
  // range check (undefined behaviour, found by fuzz/fuzz_raw in the same pattern).
  const bool kind_ok = !std::is_integral_v<T> || std::is_same_v<T, bool> || node.is_integer();
  if (auto v = kind_ok ? node.value<T>() : std::nullopt) return *v;
  throw InputError(fmt::format("{}: '{}' must be {}", where(file, node), key, expected));
}

template <typename T>
void optional_value(const std::filesystem::path& file, const toml::table& table, const char* key,
                    const char* expected, T& out) {
  if (const toml::node* node = table.get(key)) out = required<T>(file, *node, key, expected);
}

std::array<double, 3> triple(const std::filesystem::path& file, const toml::node& node,
                             const char* key) {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 3) {
    throw InputError(fmt::format("{}: '{}' must be an array of 3 numbers", where(file, node), key));
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) out[i] = required<double>(file, *a->get(i), key, "a number");
  return out;
}

// A key the job does not know is a typo, not something to skip silently.
void reject_unknown_keys(const std::filesystem::path& file, const toml::table& table,
                         std::string_view context, std::initializer_list<std::string_view> known) {
  for (auto&& [key, node] : table) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || key.str() == k;
    if (!ok) {
      std::string names;
      for (std::string_view k : known) names += fmt::format("{}{}", names.empty() ? "" : ", ", k);
      throw InputError(fmt::format("{}: unknown key '{}' in {}: expected one of {}",
                                   where(file, node), key.str(), context, names));
    }
  }
}

}  // namespace

BuildJob load_build_job(const std::filesystem::path& path) {
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: {}", path.string(), e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  BuildJob job;
  reject_unknown_keys(path, root, "the job", {"input", "output", "build"});
  if (const toml::node* input = root.get("input"); input != nullptr && !input->is_table()) {
    job.input =
        required<std::string>(path, *input, "input", "a file path string or an [input] table");
  }
  std::string output;
  optional_value(path, root, "output", "a file path string", output);
  job.output = output;

  if (const toml::table* b = root["build"].as_table()) {
    reject_unknown_keys(
        path, *b, "[build]",
        {"kind", "block_width", "overlap", "inner_overlap", "brick_size", "max_iterations",
         "separation_threshold", "min_barycentre_distance", "solver", "memory_limit",
         "reconstruction", "construction", "inner_construction", "split_margin", "inner_resample",
         "inner_side_values"});
    BuildConfig& c = job.config;
    SplitParams& p = c.split;
    std::string kind, solver, construction, inner_construction, inner_resample, inner_values;
    optional_value(path, *b, "kind", "\"label\", \"intensity\" or \"auto\"", kind);
    if (!kind.empty()) {
      if (const auto parsed =
              parse_value_kind_or_auto(kind, where(path, *b->get("kind")) + ": 'kind' =")) {
        c.value_kind = *parsed;
        job.value_kind_given = true;
      }
    }
    int64_t n = p.block_width, m = p.overlap, mi = c.inner_overlap, s = c.brick_size,
            it = p.max_iterations;
    optional_value(path, *b, "block_width", "an integer", n);
    optional_value(path, *b, "overlap", "an integer", m);
    optional_value(path, *b, "inner_overlap", "an integer", mi);
    optional_value(path, *b, "brick_size", "an integer", s);
    optional_value(path, *b, "max_iterations", "an integer", it);
    p.block_width = int(n);
    p.overlap = int(m);
    c.inner_overlap = int(mi);
    c.brick_size = int(s);
    p.max_iterations = int(it);
    optional_value(path, *b, "separation_threshold", "a number", p.separation_threshold);
    optional_value(path, *b, "min_barycentre_distance", "a number", p.min_barycentre_distance);
    optional_value(path, *b, "solver", "\"lloyd\" or \"exact\"", solver);
    optional_value(path, *b, "memory_limit", "a size string such as \"2G\"", job.memory_limit);
    std::string reconstruction;
    optional_value(path, *b, "reconstruction", "\"split\", \"nearest\" or \"linear\"",
                   reconstruction);
    // "FILE:LINE:COL: 'KEY' =": what a value's parser names when it refuses the value.
    auto key = [&](const char* k) { return where(path, *b->get(k)) + ": '" + k + "' ="; };
    if (!reconstruction.empty())
      c.reconstruction = parse_reconstruction(reconstruction, key("reconstruction"));
    if (!solver.empty()) p.solver = parse_solver(solver, key("solver"));
    // Named as in the work directory's plan.json (pipeline/build_setup.cpp).
    optional_value(path, *b, "construction", "\"error\" or \"threshold\"", construction);
    optional_value(path, *b, "inner_construction", "\"error\" or \"threshold\"",
                   inner_construction);
    optional_value(path, *b, "split_margin", "a number", p.split_margin);
    optional_value(path, *b, "inner_resample", "\"mean\" or \"dominant\"", inner_resample);
    optional_value(path, *b, "inner_side_values", "\"median\" or \"mean\"", inner_values);
    if (!construction.empty()) p.set_choice(parse_split_choice(construction, key("construction")));
    if (!inner_construction.empty())
      p.inner_choice = parse_split_choice(inner_construction, key("inner_construction"));
    if (!inner_resample.empty())
      p.inner_resample = parse_inner_resample(inner_resample, key("inner_resample"));
    if (!inner_values.empty())
      p.inner_side_values = parse_split_values(inner_values, key("inner_side_values"));
  }
  if (const toml::table* in = root["input"].as_table()) {
    reject_unknown_keys(
        path, *in, "[input]",
        {"path", "dims", "type", "byte_order", "header_bytes", "dataset", "f32_range", "f32_bits"});
    optional_value(path, *in, "path", "a file path string", job.input);
    VolumeOpenOptions& o = job.open_options;
    if (const toml::node* d = in->get("dims")) {
      const auto v = triple(path, *d, "dims");
      o.dims = Index3{int64_t(v[0]), int64_t(v[1]), int64_t(v[2])};
    }
    std::string type, order;
    optional_value(path, *in, "type", "a voxel type string", type);
    if (!type.empty()) {
      o.type = parse_voxel_type(type, where(path, *in->get("type")) + ": 'type' =");
    }
    optional_value(path, *in, "byte_order", "\"little\" or \"big\"", order);
    if (!order.empty())
      o.byte_order =
          parse_byte_order(order, where(path, *in->get("byte_order")) + ": 'byte_order' =");
    int64_t header_bytes = 0, bits = job.config.f32_bits;
    optional_value(path, *in, "header_bytes", "an integer", header_bytes);
    o.header_bytes = uint64_t(header_bytes);
    optional_value(path, *in, "dataset", "an HDF5 dataset path string", o.hdf5_dataset);
    if (const toml::node* r = in->get("f32_range")) {
      const toml::array* a = r->as_array();
      if (a == nullptr || a->size() != 2) {
        throw InputError(fmt::format("{}: 'f32_range' must be [low, high]", where(path, *r)));
      }
      job.config.f32_range =
          std::pair{float(required<double>(path, *a->get(0), "f32_range", "a number")),
                    float(required<double>(path, *a->get(1), "f32_range", "a number"))};
    }
    optional_value(path, *in, "f32_bits", "8 or 16", bits);
    job.config.f32_bits = int(bits);
  }
  return job;
}

}  // namespace svx
