#pragma once
// One build per output at a time. The lock is the file "<output>.lock", held with flock() for
// as long as the build runs and naming its holder ("host pid start-time"). The kernel drops a
// flock when its holder dies, so a lock left by a killed build is stale by construction and
// simply taken over; where the file system does not support flock (some network file systems),
// the recorded holder decides: the lock is stale when it was taken on this host by a process
// that no longer runs, else it is held.
//
// A second build onto the same output fails at once with "another build is writing ... (pid N on
// host H, since ...)", before it touches the checkpoints (so --restart cannot discard the live
// build's work).

#include <filesystem>
#include <string>

namespace svx {

class BuildLock {
 public:
  // Takes the lock or throws IoError naming the lock file and its holder.
  explicit BuildLock(std::filesystem::path lock_path);
  ~BuildLock();  // removes the lock file and releases it
  BuildLock(const BuildLock&) = delete;
  BuildLock& operator=(const BuildLock&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // "host pid time" of the build whose stale lock this one replaced, or empty.
  const std::string& replaced_stale_holder() const { return stale_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  bool flocked_ = false;
  std::string stale_;
};

// "host pid unix-seconds" of this process, as written into the lock file.
std::string lock_holder_text();

}  // namespace svx
