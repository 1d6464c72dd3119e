#pragma once
// A build job as a user writes it: a TOML file (configs/*.toml) naming the input, the output
// and the build parameters. Command-line flags override the file's values (app/build_main.cpp).
//
//   input = "data/bonsai.nii.gz"       # any format io/volume_reader.h opens
//   output = "out/bonsai.svxdb"
//   [build]  kind = "label" | "intensity" | "auto" (default: guessed), reconstruction = "split" |
//   "nearest" | "linear", block_width, overlap,
//            inner_overlap, brick_size, separation_threshold, max_iterations, solver = "lloyd" |
//            "exact", min_barycentre_distance, memory_limit = "2G" (per rank)
//
// An input that needs more than its name (a raw file without a sidecar, an HDF5 dataset, an
// f32 range) is an [input] table instead of the `input` string (TOML allows one or the other):
//   [input]  path, dims = [x, y, z], type, byte_order, header_bytes, dataset (HDF5),
//            f32_range = [lo, hi], f32_bits = 8 | 16
//
// Relative paths are taken relative to the current directory, as for command-line paths.

#include <filesystem>
#include <string>

#include "io/volume_reader.h"
#include "pipeline/build_config.h"

namespace svx {

struct BuildJob {
  std::string input;
  std::filesystem::path output;
  VolumeOpenOptions open_options;
  BuildConfig config;
  // Whether the job file set [build] kind; if not, the program guesses the kind from the input
  // (io/value_kind_guess.h) and config.value_kind is only a placeholder.
  bool value_kind_given = false;
  std::string memory_limit;  // as written ("512M"); parsed by the program
};

// Throws InputError naming the file, the line and column, and what was expected.
BuildJob load_build_job(const std::filesystem::path& path);

}  // namespace svx
