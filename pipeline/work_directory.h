#pragma once
// The checkpoint directory of a build, "<output>.work/" beside the output (a shared file system
// on a cluster: every rank writes its units there and the merge reads them all):
//
//   plan.json              what the build is (input, parameters, plan): a resumed build must match
//   units/d<depth>/<unit>.unit   one committed work unit each (pipeline/unit_file.h)
//   queue/d<depth>         the level's unit counter the ranks claim from (pipeline/unit_queue.h)
//
// The journal is the set of unit files: a unit is done exactly when its file exists, because it
// is only ever renamed into place complete.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "partition/build_plan.h"
#include "pipeline/unit_file.h"

namespace svx {

// The layout of the work directory itself, stored in plan.json as "work_layout" (docs/FORMAT.md
// §11). 1: one file per unit, no "work_layout" key (svx before this key existed); 2: the same
// files, the key written. A directory of any other layout is refused, never half-read.
inline constexpr int kWorkLayoutVersion = 2;

class WorkDirectory {
 public:
  explicit WorkDirectory(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path unit_path(const WorkUnit& unit) const;
  bool has_unit(const WorkUnit& unit) const;
  void commit_unit(const UnitFile& unit) const;
  // FormatError / IoError naming the file when it is missing or damaged.
  UnitFile load_unit(const WorkUnit& unit) const;

  // Creates the directory for a build described by `fingerprint`, or checks that an existing
  // one belongs to the same build: a different one is refused (InputError listing the keys that
  // changed) unless `restart` (which discards its units, also those of the same build) or
  // `discard_other_build` (--overwrite: discards a different build's units, resumes the same
  // build's). A directory of another layout (kWorkLayoutVersion) is refused the same way, naming
  // the versions. Units left without a plan.json (a directory half removed) are discarded. On a
  // resume every unit file is read once: a damaged one (checksum, truncation, wrong unit) is
  // removed, so that it is built again, and named in `notes`. Returns the number of intact
  // committed units found (0 for a fresh build). The caller holds the build lock.
  std::size_t prepare(const nlohmann::json& fingerprint, bool restart,
                      bool discard_other_build = false,
                      std::vector<std::string>* notes = nullptr) const;
  // The leftovers of a build that finished: when `output` exists and this directory has no
  // plan.json or one no newer than the output (the database was committed after the plan, so
  // it is the database this directory built), removes the directory and returns true. A work
  // directory newer than the output (an interrupted --overwrite rebuild) is kept.
  bool remove_if_finished(const std::filesystem::path& output) const;
  // After the database is committed.
  void remove() const;

 private:
  std::size_t check_units(std::vector<std::string>* notes) const;

  std::filesystem::path root_;
};

}  // namespace svx
