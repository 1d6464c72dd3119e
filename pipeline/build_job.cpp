#include "pipeline/build_job.h"

#include <fmt/format.h>

#include <limits>

#include "core/error.h"
#include "core/split_names.h"
#include "core/toml_fields.h"

namespace svx {

BuildJob load_build_job(const std::filesystem::path& path) {
  const TomlFields f{path.string()};
  const toml::table root = f.parse_file();
  BuildJob job;
  f.reject_unknown_keys(root, "the job", {"input", "output", "build"});
  if (const toml::node* input = root.get("input"); input != nullptr && !input->is_table()) {
    job.input = f.string(*input, "", "input", "a file path string or an [input] table");
  }
  std::string output;
  f.optional(root, "", "output", output, "a file path string");
  job.output = output;

  if (const toml::table* b = root["build"].as_table()) {
    f.reject_unknown_keys(
        *b, "[build]",
        {"kind", "block_width", "overlap", "inner_overlap", "brick_size", "max_iterations",
         "separation_threshold", "min_barycentre_distance", "solver", "memory_limit",
         "reconstruction", "construction", "inner_construction", "split_margin", "inner_resample",
         "inner_side_values"});
    BuildConfig& c = job.config;
    SplitParams& p = c.split;
    // "FILE:LINE:COL: 'KEY' =": what a value's parser names when it refuses the value.
    auto key = [&](const char* k) { return f.where(*b->get(k)) + ": '" + k + "' ="; };
    auto choice = [&](const char* k, const char* expected) {
      std::string v;
      f.optional(*b, "", k, v, expected);
      return v;
    };
    if (const std::string kind = choice("kind", "\"label\", \"intensity\" or \"auto\"");
        !kind.empty()) {
      if (const auto parsed = parse_value_kind_or_auto(kind, key("kind"))) {
        c.value_kind = *parsed;
        job.value_kind_given = true;
      }
    }
    // Integers that fit an int; BuildConfig::validate() holds the rules for their values.
    f.optional(*b, "", "block_width", p.block_width);
    f.optional(*b, "", "overlap", p.overlap);
    if (int m = 0; f.optional(*b, "", "inner_overlap", m)) c.inner_overlap = m;
    f.optional(*b, "", "brick_size", c.brick_size);
    f.optional(*b, "", "max_iterations", p.max_iterations);
    f.optional(*b, "", "separation_threshold", p.separation_threshold);
    f.optional(*b, "", "min_barycentre_distance", p.min_barycentre_distance);
    f.optional(*b, "", "memory_limit", job.memory_limit, "a size string such as \"2G\"");
    f.optional(*b, "", "split_margin", p.split_margin);
    if (const std::string v = choice("reconstruction", "\"split\", \"nearest\" or \"linear\"");
        !v.empty())
      c.reconstruction = parse_reconstruction(v, key("reconstruction"));
    if (const std::string v = choice("solver", "\"lloyd\" or \"exact\""); !v.empty())
      p.solver = parse_solver(v, key("solver"));
    // Named as in the work directory's plan.json (pipeline/build_setup.cpp).
    if (const std::string v = choice("construction", "\"error\" or \"threshold\""); !v.empty())
      p.set_choice(parse_split_choice(v, key("construction")));
    if (const std::string v = choice("inner_construction", "\"error\" or \"threshold\"");
        !v.empty())
      p.inner_choice = parse_split_choice(v, key("inner_construction"));
    if (const std::string v = choice("inner_resample", "\"mean\" or \"dominant\""); !v.empty())
      p.inner_resample = parse_inner_resample(v, key("inner_resample"));
    if (const std::string v = choice("inner_side_values", "\"median\" or \"mean\""); !v.empty())
      p.inner_side_values = parse_split_values(v, key("inner_side_values"));
  }
  if (const toml::table* in = root["input"].as_table()) {
    f.reject_unknown_keys(
        *in, "[input]",
        {"path", "dims", "type", "byte_order", "header_bytes", "dataset", "f32_range", "f32_bits"});
    f.optional(*in, "", "path", job.input, "a file path string");
    VolumeOpenOptions& o = job.open_options;
    if (const toml::node* d = in->get("dims")) {
      // Positive and representable; io/volume_limits.h refuses what no volume can be.
      const auto v = f.integers3(*d, "", "dims", 1, std::numeric_limits<int64_t>::max());
      o.dims = Index3{v[0], v[1], v[2]};
    }
    std::string type, order;
    if (f.optional(*in, "", "type", type, "a voxel type string"))
      o.type = parse_voxel_type(type, f.where(*in->get("type")) + ": 'type' =");
    if (f.optional(*in, "", "byte_order", order, "\"little\" or \"big\""))
      o.byte_order = parse_byte_order(order, f.where(*in->get("byte_order")) + ": 'byte_order' =");
    int64_t header_bytes = 0;
    f.optional(*in, "", "header_bytes", header_bytes, 0);
    o.header_bytes = uint64_t(header_bytes);
    f.optional(*in, "", "dataset", o.hdf5_dataset, "an HDF5 dataset path string");
    if (const toml::node* r = in->get("f32_range")) {
      const toml::array* a = r->as_array();
      if (a == nullptr || a->size() != 2) f.fail(*r, "", "'f32_range' must be [low, high]");
      job.config.f32_range = std::pair{float(f.number(*a->get(0), "", "f32_range")),
                                       float(f.number(*a->get(1), "", "f32_range"))};
    }
    f.optional(*in, "", "f32_bits", job.config.f32_bits);
  }
  return job;
}

}  // namespace svx
