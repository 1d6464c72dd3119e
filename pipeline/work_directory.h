#pragma once
// The checkpoint directory of a build, "<output>.work/" beside the output (a shared file system
// on a cluster: every rank writes its units there and the merge reads them all):
//
//   plan.json                   what the build is (input, parameters, plan, "work_layout"): a
//                               resumed build must match
//   segments/r<R>-a<A>.seg      append-only: every unit rank R committed in run (attempt) A,
//                               one CRC-checked record each (docs/FORMAT.md §11)
//   index                       written by the root when a run starts: the run's attempt number
//                               and where each unit committed by earlier runs lies
//   queue/d<depth>              the level's unit counter the ranks claim from
//   (pipeline/unit_queue.h)
//
// The journal is the set of complete records: a unit is committed exactly when a record of it
// is complete and its checksums hold, because a record is written and fsynced before the unit
// counts as done. A record torn by a crash is ignored (the unit is built again); the files scale
// with ranks × runs, not with units. Every run writes new segments (its attempt number in the
// name), so no process ever appends to a file an earlier run's process may still hold open.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "partition/build_plan.h"
#include "pipeline/unit_file.h"

namespace svx {

// The layout of the work directory itself, stored in plan.json as "work_layout" (docs/FORMAT.md
// §11). 1: one file per unit, no "work_layout" key (svx before this key existed); 2: the same
// files, the key written; 3: per-rank segment files and the index. A directory of any other
// layout is refused, never half-read.
inline constexpr int kWorkLayoutVersion = 3;

// What a read-only scan of a work directory finds (WorkDirectory::inspect, `svx info <dir>`).
struct WorkInspection {
  int layout = 0;  // plan.json's "work_layout" (1 when absent; 0: no plan.json)
  struct Segment {
    std::string file;  // name under segments/
    uint32_t rank = 0, attempt = 0;
    uint64_t bytes = 0;        // file size
    uint64_t valid_bytes = 0;  // up to the end of the last record read intact
    uint64_t records = 0;      // intact records (duplicates included)
  };
  std::vector<Segment> segments;  // in (attempt, rank) order
  struct Unit {
    WorkUnit unit;
    std::size_t segment = 0;  // index into segments
    uint64_t offset = 0;      // of the record
    uint64_t length = 0;      // of the unit bytes (the record's payload)
  };
  std::vector<Unit> units;          // one per committed unit (the first intact record), key order
  uint64_t duplicates = 0;          // intact records of units already found earlier
  std::vector<std::string> damage;  // one line per record or tail not taken
};

class WorkDirectory {
 public:
  explicit WorkDirectory(std::filesystem::path root);
  ~WorkDirectory();
  WorkDirectory(const WorkDirectory&) = delete;
  WorkDirectory& operator=(const WorkDirectory&) = delete;

  const std::filesystem::path& root() const { return root_; }

  // Creates the directory for a build described by `fingerprint`, or checks that an existing
  // one belongs to the same build: a different one is refused (InputError listing the keys that
  // changed) unless `restart` (which discards its units, also those of the same build) or
  // `discard_other_build` (--overwrite: discards a different build's units, resumes the same
  // build's). A directory of another layout (kWorkLayoutVersion) is refused the same way, naming
  // the versions. Segments left without a plan.json (a directory half removed) are discarded.
  // On a resume every segment is read once: a record that is torn or damaged is not taken (its
  // unit is built again) and named in `notes`, segments without an intact record are removed.
  // Writes the index for this run (a new attempt number) and attaches this process as rank 0.
  // Returns the number of intact committed units found (0 for a fresh build). The caller holds
  // the build lock.
  std::size_t prepare(const nlohmann::json& fingerprint, bool restart,
                      bool discard_other_build = false, std::vector<std::string>* notes = nullptr);
  // Every other rank, after the root's prepare: reads the index, commits as `rank`.
  void attach(int rank);
  // Learns the units this run's other ranks committed so far. Safe while they append: a record
  // is taken once its header is intact, and commit_unit writes the header after the payload.
  void refresh();
  // The same for one rank's segment of this run only (it announced a commit: Transport),
  // without listing the directory.
  void refresh_rank(int rank);

  bool has_unit(const WorkUnit& unit) const;
  // Appends the unit to this rank's segment and fsyncs it; IoError naming the segment.
  void commit_unit(const UnitFile& unit);
  // FormatError / IoError naming the segment and offset when the unit is missing or damaged.
  // Safe to call from several threads at once (the assembly reads ahead in parallel), as long
  // as nothing refreshes or commits meanwhile.
  UnitFile load_unit(const WorkUnit& unit) const;
  std::size_t committed_units() const;
  // The largest committed unit's bytes as stored (what load_unit holds of it).
  uint64_t largest_unit_bytes() const;

  // Reads what the directory holds without changing anything (also while a build appends).
  WorkInspection inspect() const;

  // The leftovers of a build that finished: when `output` exists and this directory has no
  // plan.json or one no newer than the output (the database was committed after the plan, so
  // it is the database this directory built), removes the directory and returns true. A work
  // directory newer than the output (an interrupted --overwrite rebuild) is kept.
  bool remove_if_finished(const std::filesystem::path& output) const;
  // After the database is committed.
  void remove();

 private:
  struct State;
  void write_index(const WorkInspection& found);
  // Takes the records of a segment of this run past what was read of it before.
  void walk_segment(const std::string& file, uint32_t rank);

  std::filesystem::path root_;
  std::unique_ptr<State> state_;
};

}  // namespace svx
