#pragma once
// Ranks balanced by work: the units of a level are not dealt out in advance but claimed, one at
// a time, from a counter every rank of the build shares — a file "queue/d<depth>" in the work
// directory (which the ranks share anyway), read and advanced under an exclusive flock(2). A
// rank that draws cheap units simply draws more of them, whatever the volume's content, so a
// volume whose shapes all sit in one corner balances like a uniform one. Which rank builds a
// unit never changes its content (a unit depends only on its inputs), so the database is the
// same for any rank count; a resumed build starts the counters afresh and skips the units that
// are committed.

#include <cstdint>
#include <filesystem>

namespace svx {

class UnitQueue {
 public:
  // Opens (creating it empty if needed) the counter of `depth` under `work_root`/queue.
  UnitQueue(const std::filesystem::path& work_root, int depth);
  ~UnitQueue();
  UnitQueue(const UnitQueue&) = delete;
  UnitQueue& operator=(const UnitQueue&) = delete;

  // The next index no rank has claimed yet: 0, 1, 2, … over all ranks together. IoError
  // naming the file when it cannot be locked, read or written.
  uint64_t claim();

  // The counters' folder (WorkDirectory::prepare empties it before a build starts).
  static std::filesystem::path folder(const std::filesystem::path& work_root);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace svx
