#pragma once
// svx-build's use of MPI, in one place: start-up (also without mpirun: MPI's singleton start),
// the halo exchange between neighbour ranks, progress messages to rank 0, collectives for the
// plan and the final summary. The build itself never calls MPI directly.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/level_builds.h"

namespace svx {

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }

  // Root's string to everyone (e.g. an error found while preparing the work directory).
  std::string broadcast(const std::string& from_root) const;
  // Every rank's value, on the root (empty elsewhere).
  std::vector<double> gather(double value) const;
  // Waits for every rank, calling `poll` meanwhile (the root drains progress messages).
  void barrier(const std::function<void()>& poll) const;
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

// Halo exchange with MPI_Sendrecv between z-neighbours (rank − 1 below, rank + 1 above).
class MpiHaloExchange final : public HaloExchange {
 public:
  explicit MpiHaloExchange(const MpiSession& session) : session_(session) {}
  std::pair<std::vector<uint8_t>, std::vector<uint8_t>> exchange(const std::vector<uint8_t>& to_below,
                                                                 const std::vector<uint8_t>& to_above,
                                                                 bool has_below, bool has_above) override;

 private:
  const MpiSession& session_;
};

// Work done on other ranks, reported to rank 0 without blocking anyone.
class ProgressChannel {
 public:
  explicit ProgressChannel(const MpiSession& session) : session_(session) {}
  ~ProgressChannel();
  // Work done, of which `resumed` was found already committed (non-root ranks).
  void report(uint64_t work, uint64_t resumed);
  // Root: {work, resumed} reported since the last call.
  std::pair<uint64_t, uint64_t> drain();

 private:
  const MpiSession& session_;
  struct Pending;
  std::vector<Pending*> pending_;
};

}  // namespace svx
