#pragma once
// What the ranks of one build say to each other, and nothing else: the build driver
// (merge/build_driver.h) runs the same phases against any Transport. MpiTransport
// (pipeline/mpi_transport.h) carries it between the processes of an MPI job; LoopbackTransport
// (pipeline/loopback_transport.h) between threads of one process (one rank, or several for
// tests). Every call but report_progress is collective: every rank makes it, in the same order.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace svx {

class Transport {
 public:
  virtual ~Transport() = default;

  virtual int rank() const = 0;
  virtual int size() const = 0;
  bool root() const { return rank() == 0; }

  // Root's string to everyone (e.g. an error found while preparing the work directory).
  virtual std::string broadcast(const std::string& from_root) = 0;
  // Every rank's value, on the root (empty elsewhere).
  virtual std::vector<double> gather(double value) = 0;
  // The values of the ranks that share the root's node (its memory and CPUs), the root's
  // first, on the root (empty elsewhere).
  virtual std::vector<std::string> gather_on_root_node(const std::string& value) = 0;
  // Waits for every rank, calling `poll` meanwhile (the root drains progress messages).
  virtual void barrier(const std::function<void()>& poll) = 0;

  // Work done on this rank (non-root ranks), of which `resumed` was found already committed.
  virtual void report_progress(uint64_t work, uint64_t resumed) = 0;
  // Root: {work, resumed} the other ranks reported since the last call.
  virtual std::pair<uint64_t, uint64_t> drain_progress() = 0;
  // Commit notices, not collective: instead of polling the work directory, a rank waiting
  // for units other ranks build learns which ranks committed. announce_commit: after each unit
  // this rank commits. wait_for_commits: the ranks that committed a unit since this rank was
  // last told (by this or an earlier wait), or empty once `timeout` has passed; `first` when a
  // new wait begins. settle_commits (collective, once no rank waits any more): no notice is
  // left in flight.
  virtual void announce_commit() = 0;
  virtual std::vector<int> wait_for_commits(bool first, std::chrono::milliseconds timeout) = 0;
  virtual void settle_commits() = 0;
  // Not collective: throws when another rank of the build has failed, where only this call can
  // tell (a rank waiting outside a collective, e.g. for a unit another rank builds). An MPI job
  // needs none: a failed rank ends the job (MPI_Abort).
  virtual void check_peers() {}
};

}  // namespace svx
