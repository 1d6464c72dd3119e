// The Python module `svx` (pybind11): open a database and read any level of it as numpy
// arrays, render it, open volumes through the same readers as the CLI, and build a database in
// this process. docs/PYTHON.md documents the API; python/tests/ holds its pytest suite.

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "core/split_names.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "io/volume_reader.h"
#include "merge/database_metadata.h"
#include "merge/octree_builder.h"
#include "pipeline/build_setup.h"
#include "python/level_sampler.h"
#include "render/render_names.h"
#include "render/renderer.h"
#include "render/settings_file.h"
#include "render/transfer_resolve.h"

namespace py = pybind11;

namespace svx::python {
namespace {

py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}
nlohmann::json to_json(const py::handle& o) {
  return nlohmann::json::parse(py::module_::import("json").attr("dumps")(o).cast<std::string>());
}

Box3 box_from(const py::object& box, Index3 dims) {
  if (box.is_none()) return {{0, 0, 0}, dims};
  const auto corners = box.cast<std::pair<std::array<int64_t, 3>, std::array<int64_t, 3>>>();
  return {{corners.first[0], corners.first[1], corners.first[2]},
          {corners.second[0], corners.second[1], corners.second[2]}};
}

py::dict header_dict(const DatabaseHeader& h) {
  py::dict d;
  d["format_version"] = fmt::format("{}.{}", h.format_major, h.format_minor);
  d["dims"] = py::make_tuple(h.dims.x, h.dims.y, h.dims.z);
  d["spacing"] = py::make_tuple(h.spacing[0], h.spacing[1], h.spacing[2]);
  d["source_type"] = std::string(voxel_type_name(h.source_type));
  d["value_kind"] = std::string(value_kind_name(h.value_kind));
  d["value_bits"] = int(h.value_bits);
  d["reconstruction"] = std::string(reconstruction_name(h.reconstruction));
  d["block_width"] = int(h.block_width);
  d["overlap"] = int(h.overlap);
  d["inner_overlap"] = int(h.inner_overlap);
  d["brick_size"] = int(h.brick_size);
  d["depth_count"] = int(h.depth_count);
  d["value_offset"] = h.value_offset;
  d["value_scale"] = h.value_scale;
  return d;
}

class Database {
 public:
  explicit Database(const std::string& path) : path_(path), reader_(path) {}

  const std::string& path() const { return path_; }
  const DatabaseReader& reader() const { return reader_; }
  py::dict header() const { return header_dict(reader_.header()); }
  py::object metadata() const { return to_python(reader_.metadata()); }

  py::object histogram() const {
    const nlohmann::json meta = reader_.metadata();
    if (!meta.contains("histogram")) return py::none();
    return to_python(meta["histogram"]);
  }

  py::list levels() const {
    const DatabaseHeader& h = reader_.header();
    const OctreeLayout layout(h.dims, h.block_width, h.brick_size);
    struct Count {
      uint64_t nodes = 0, constant = 0, split = 0;
    };
    std::vector<Count> counts(h.depth_count);
    reader_.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
      if (k.depth >= counts.size()) return;
      ++counts[k.depth].nodes;
      counts[k.depth].constant += s.is_constant() ? 1 : 0;
      counts[k.depth].split += s.split_count;
    });
    py::list out;
    for (int level = 0; level < int(h.depth_count); ++level) {
      const int depth = layout.leaf_depth() - level;
      const Index3 d = level_dims(h, level);
      py::dict l;
      l["level"] = level;
      l["depth"] = depth;
      l["dims"] = py::make_tuple(d.x, d.y, d.z);
      l["voxel_width"] = int64_t(1) << level;
      l["cell_width"] = layout.cell_width(depth);
      l["nodes"] = counts[std::size_t(depth)].nodes;
      l["constant_nodes"] = counts[std::size_t(depth)].constant;
      l["split_cells"] = counts[std::size_t(depth)].split;
      out.append(l);
    }
    return out;
  }

  py::array read(int level, const py::object& box_arg) const {
    const DatabaseHeader& h = reader_.header();
    if (level < 0 || level >= int(h.depth_count)) {
      throw InputError(describe(path_, fmt::format("level {} does not exist (levels 0 to {})",
                                                   level, int(h.depth_count) - 1)));
    }
    const Box3 box = box_from(box_arg, level_dims(h, level));
    const Index3 s = box.size();
    if (s.x < 0 || s.y < 0 || s.z < 0) {
      throw InputError(describe(path_, "box: every hi must be at least its lo"));
    }
    auto fill = [&](auto tag) {
      using T = decltype(tag);
      py::array_t<T> values({s.z, s.y, s.x});
      std::span<T> dst(values.mutable_data(), std::size_t(box.volume()));
      {
        py::gil_scoped_release release;
        read_level_box(reader_, level, box, dst);
      }
      return py::array(values);
    };
    return h.value_bits <= 8 ? fill(uint8_t{}) : fill(uint16_t{});
  }

 private:
  std::string path_;
  DatabaseReader reader_;
};

class Volume {
 public:
  Volume(const std::string& spec, const VolumeOpenOptions& options)
      : reader_(open_volume(spec, options)) {}

  py::dict info() const {
    const VolumeInfo& v = reader_->info();
    py::dict d;
    d["path"] = v.path;
    d["format"] = v.format;
    d["dims"] = py::make_tuple(v.dims.x, v.dims.y, v.dims.z);
    d["type"] = std::string(voxel_type_name(v.type));
    d["spacing"] = py::make_tuple(v.spacing[0], v.spacing[1], v.spacing[2]);
    d["compressed"] = v.compressed;
    py::dict details;
    for (const auto& [k, value] : v.details) details[py::str(k)] = value;
    d["details"] = details;
    d["warnings"] = v.warnings;  // what svx did not take as written, and a reader run in process
    return d;
  }

  py::array read(const py::object& box_arg) const {
    const VolumeInfo& v = reader_->info();
    const Box3 box = box_from(box_arg, v.dims);
    const Index3 s = box.size();
    if (s.x < 0 || s.y < 0 || s.z < 0) {
      throw InputError(describe(v.path, "box: every hi must be at least its lo"));
    }
    const char* dtype = v.type == VoxelType::kU8    ? "uint8"
                        : v.type == VoxelType::kU16 ? "uint16"
                        : v.type == VoxelType::kI16 ? "int16"
                                                    : "float32";
    py::array out(py::dtype(dtype), std::vector<py::ssize_t>{s.z, s.y, s.x});
    std::span<std::byte> bytes(static_cast<std::byte*>(out.mutable_data()),
                               std::size_t(out.nbytes()));
    {
      py::gil_scoped_release release;
      reader_->read_box(box, bytes);
    }
    return out;
  }

 private:
  std::unique_ptr<VolumeReader> reader_;
};

VolumeOpenOptions open_options(const py::kwargs& kw, std::vector<std::string>& used) {
  VolumeOpenOptions o;
  auto take = [&](const char* key) -> py::object {
    if (!kw.contains(key)) return py::none();
    used.push_back(key);
    return kw[key];
  };
  if (auto v = take("dims"); !v.is_none()) {
    const auto d = v.cast<std::array<int64_t, 3>>();
    o.dims = Index3{d[0], d[1], d[2]};
  }
  if (auto v = take("type"); !v.is_none()) {
    o.type = parse_voxel_type(v.cast<std::string>(), "--type");
  }
  if (auto v = take("byte_order"); !v.is_none()) {
    o.byte_order = parse_byte_order(v.cast<std::string>(), "--byte-order");
  }
  if (auto v = take("header_bytes"); !v.is_none()) o.header_bytes = v.cast<uint64_t>();
  if (auto v = take("spacing"); !v.is_none()) o.spacing = v.cast<std::array<double, 3>>();
  if (auto v = take("dataset"); !v.is_none()) o.hdf5_dataset = v.cast<std::string>();
  return o;
}

void reject_unknown(const py::kwargs& kw, const std::vector<std::string>& used, const char* fn) {
  for (const auto& item : kw) {
    const std::string key = item.first.cast<std::string>();
    if (std::find(used.begin(), used.end(), key) == used.end()) {
      throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}'", fn, key));
    }
  }
}

// svx.build(input, output, **options): the single-process build (merge/octree_builder.h),
// with svx-build's option names (dashes as underscores).
py::dict build(const std::string& input, const std::string& output, const py::kwargs& kw) {
  std::vector<std::string> used;
  const VolumeOpenOptions open = open_options(kw, used);
  auto take = [&](const char* key) -> py::object {
    if (!kw.contains(key)) return py::none();
    used.push_back(key);
    return kw[key];
  };
  BuildConfig c;
  if (auto v = take("kind"); !v.is_none()) {
    const std::string k = v.cast<std::string>();
    c.value_kind = parse_value_kind(k, "--kind");
  }
  if (auto v = take("reconstruction"); !v.is_none()) {
    c.reconstruction = parse_reconstruction(v.cast<std::string>(), "--reconstruction");
  }
  if (auto v = take("solver"); !v.is_none()) {
    c.split.solver = parse_solver(v.cast<std::string>(), "--solver");
  }
  if (auto v = take("block_width"); !v.is_none()) c.split.block_width = v.cast<int>();
  if (auto v = take("overlap"); !v.is_none()) c.split.overlap = v.cast<int>();
  if (auto v = take("inner_overlap"); !v.is_none()) c.inner_overlap = v.cast<int>();
  if (auto v = take("brick_size"); !v.is_none()) c.brick_size = v.cast<int>();
  if (auto v = take("iterations"); !v.is_none()) c.split.max_iterations = v.cast<int>();
  if (auto v = take("threshold"); !v.is_none()) c.split.separation_threshold = v.cast<double>();
  if (auto v = take("min_barycentre_distance"); !v.is_none()) {
    c.split.min_barycentre_distance = v.cast<double>();
  }
  if (auto v = take("f32_bits"); !v.is_none()) c.f32_bits = v.cast<int>();
  if (auto v = take("f32_range"); !v.is_none()) c.f32_range = v.cast<std::pair<float, float>>();
  bool overwrite = false;
  if (auto v = take("overwrite"); !v.is_none()) overwrite = v.cast<bool>();
  std::optional<int> threads;
  if (auto v = take("threads"); !v.is_none()) threads = v.cast<int>();
  reject_unknown(kw, used, "build");

  BuildReport report;
  {
    py::gil_scoped_release release;
    std::optional<tbb::global_control> limit;
    if (threads && *threads > 0) {
      limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(*threads));
    }
    c.validate();
    if (!overwrite && std::filesystem::exists(output)) {
      throw IoError(describe(output, "database already exists (--overwrite to replace it)"));
    }
    const auto reader = open_volume(input, open);
    DatabaseWriter db(output, make_database_header(reader->info(), c), overwrite);
    const std::string work = output + ".work";
    report = build_octree(*reader, c, db, {}, work);
    db.put_metadata(make_database_metadata(c, report, input));
    db.commit();
    std::filesystem::remove_all(work);
  }
  uint64_t bricks = 0;
  for (const auto& l : report.levels) bricks += l.stored_bricks;
  py::dict summary;
  summary["output"] = output;
  summary["seconds"] = report.seconds;
  summary["voxels"] = report.voxels;
  summary["depth_count"] = report.levels.size();
  summary["stored_bricks"] = bricks;
  return summary;
}

render::CameraKey camera_from(const py::dict& d) {
  render::CameraKey k;
  auto f3 = [](const py::handle& h) {
    const auto a = h.cast<std::array<float, 3>>();
    return render::Float3{a[0], a[1], a[2]};
  };
  std::vector<std::string> known{"azimuth",  "elevation", "distance", "target",
                                 "position", "look_at",   "up",       "fov"};
  for (const auto& item : d) {
    const std::string key = item.first.cast<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw InputError("camera: unknown key '" + key +
                       "' (expected azimuth, elevation, distance, target or position, look_at, "
                       "up; fov)");
    }
  }
  k.orbit = !d.contains("position");
  if (d.contains("azimuth")) k.azimuth = d["azimuth"].cast<float>();
  if (d.contains("elevation")) k.elevation = d["elevation"].cast<float>();
  if (d.contains("distance")) k.distance = d["distance"].cast<float>();
  if (d.contains("target")) k.target = f3(d["target"]);
  if (d.contains("position")) k.position = f3(d["position"]);
  if (d.contains("look_at")) k.look_at = f3(d["look_at"]);
  if (d.contains("up")) k.up = f3(d["up"]);
  if (d.contains("fov")) k.fov = d["fov"].cast<float>();
  return k;
}

// svx.render(db, scene=None, camera=None, transfer_function=None, width, height, backend):
// one frame as float32 premultiplied RGBA, shape (height, width, 4), row 0 at the top.
py::array render_frame(const Database& db, const py::object& scene_path, const py::object& camera,
                       const py::object& transfer_function, std::optional<int> width,
                       std::optional<int> height, const std::string& backend) {
  render::RenderSettings settings;
  if (!scene_path.is_none()) settings = render::load_settings_file(scene_path.cast<std::string>());
  settings.database = db.path();
  if (width) settings.image.width = render::checked_image_edge(*width, "width");
  if (height) settings.image.height = render::checked_image_edge(*height, "height");
  if (!camera.is_none()) settings.camera.keyframes = {camera_from(camera.cast<py::dict>())};
  const render::ImageSettings& image = settings.image;
  settings.renderer.backend = render::parse_backend(backend, "--backend");
  if (!transfer_function.is_none()) {
    settings.transfer.file.clear();
    settings.transfer.inline_tf =
        render::TransferFunction::from_json(to_json(transfer_function), "transfer_function");
    settings.transfer.inline_file = "transfer_function argument";
  }
  std::vector<render::Rgba> pixels;
  {
    py::gil_scoped_release release;
    render::Renderer renderer(settings.database, settings.renderer);
    const DatabaseHeader& h = renderer.header();
    renderer.set_transfer_function(render::resolve_transfer_function(
        settings.transfer, h, renderer.database().metadata(), settings.database));
    render::FrameSettings fs =
        render::frame_settings(settings.draw, render::path_camera(settings, 0, h),
                               renderer.default_mode(), h, "render.level");
    fs.wait_complete = true;
    renderer.render(fs, pixels);
  }
  py::array_t<float> out({py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(4)});
  float* p = out.mutable_data();
  for (const render::Rgba& c : pixels) {
    *p++ = c.r;
    *p++ = c.g;
    *p++ = c.b;
    *p++ = c.a;
  }
  return out;
}

}  // namespace
}  // namespace svx::python

PYBIND11_MODULE(svx, m) {
  using namespace svx::python;
  m.doc() = "svx: split-voxel octree databases from Python (docs/PYTHON.md)";

  // The CLI's error types; their messages are the CLI's.
  static py::exception<svx::Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<svx::InputError> input_error(m, "InputError", error.ptr());
  static py::exception<svx::FormatError> format_error(m, "FormatError", error.ptr());
  static py::exception<svx::IoError> io_error(m, "IoError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const svx::InputError& e) {
      input_error(e.what());
    } catch (const svx::FormatError& e) {
      format_error(e.what());
    } catch (const svx::IoError& e) {
      io_error(e.what());
    } catch (const svx::Error& e) {
      error(e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      io_error(e.what());
    }
  });

  py::class_<Database>(m, "Database", "An open octree database (read-only).")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("path", &Database::path)
      .def_property_readonly("header", &Database::header, "the header record as a dict")
      .def_property_readonly("metadata", &Database::metadata,
                             "the metadata record (JSON) as Python data")
      .def_property_readonly("histogram", &Database::histogram,
                             "dict: bins, bin_width, counts (sample values)")
      .def_property_readonly("levels", &Database::levels,
                             "per level (0 = finest): depth, dims, voxel_width, nodes, ...")
      .def("read", &Database::read, py::arg("level") = 0, py::arg("box") = py::none(),
           "Voxels of `box` ((x0, y0, z0), (x1, y1, z1)) in level voxels (default: the whole "
           "level) as a numpy array indexed [z, y, x] of sample values (uint8 or uint16).");

  py::class_<Volume>(m, "Volume", "An input volume opened through svx's readers.")
      .def_property_readonly("info", &Volume::info)
      .def("read", &Volume::read, py::arg("box") = py::none(),
           "Voxels of `box` ((x0, y0, z0), (x1, y1, z1)) as a numpy array indexed [z, y, x].");

  m.def(
      "open", [](const std::string& path) { return std::make_unique<Database>(path); },
      py::arg("path"), "Opens an octree database (.svxdb).");
  m.def(
      "open_volume",
      [](const std::string& spec, const py::kwargs& kw) {
        std::vector<std::string> used;
        const svx::VolumeOpenOptions o = open_options(kw, used);
        reject_unknown(kw, used, "open_volume");
        return std::make_unique<Volume>(spec, o);
      },
      py::arg("spec"), "Opens a volume (raw, NRRD, NIfTI, MetaImage, HDF5, TIFF, Zarr, DICOM).");
  m.def("build", &build, py::arg("input"), py::arg("output"),
        "Builds a database in this process; options as svx-build's flags (block_width=2, "
        "kind='label', overwrite=True, ...). Returns a summary dict.");
  m.def("render", &render_frame, py::arg("db"), py::arg("scene") = py::none(),
        py::arg("camera") = py::none(), py::arg("transfer_function") = py::none(),
        py::arg("width") = py::none(), py::arg("height") = py::none(), py::arg("backend") = "cpu",
        "Renders one frame: float32 premultiplied RGBA, shape (height, width, 4).");
}
