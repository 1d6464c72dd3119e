#pragma once
// svx-build's use of MPI, in one place: start-up (also without mpirun: MPI's singleton start)
// and the Transport (pipeline/transport.h) between the processes of the job: collectives for the
// plan and the summary, barriers, progress messages to rank 0. The build itself never calls MPI.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/transport.h"

namespace svx {

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

class MpiTransport final : public Transport {
 public:
  explicit MpiTransport(const MpiSession& session)
      : session_(session), told_(std::size_t(session.size()), 0) {}
  ~MpiTransport() override;
  MpiTransport(const MpiTransport&) = delete;
  MpiTransport& operator=(const MpiTransport&) = delete;

  int rank() const override { return session_.rank(); }
  int size() const override { return session_.size(); }
  std::string broadcast(const std::string& from_root) override;
  std::vector<double> gather(double value) override;
  std::vector<std::string> gather_on_root_node(const std::string& value) override;
  void barrier(const std::function<void()>& poll) override;
  void report_progress(uint64_t work, uint64_t resumed) override;
  std::pair<uint64_t, uint64_t> drain_progress() override;
  void announce_commit() override;
  std::vector<int> wait_for_commits(bool first, std::chrono::milliseconds timeout) override;
  void settle_commits() override;

 private:
  // Answers the subscriptions of waiting ranks (below); every call that waits makes it.
  void serve();
  // Lets MPI take in what arrived while this rank made no MPI call (a unit's build): Open MPI's
  // MPI_Iprobe matches only messages already taken in, then progresses, so the first probe
  // after seconds of building missed a subscription sent meanwhile, and its sender waited a
  // second more for the directory read (tests/mpi commit_notices); the root's progress count
  // lagged a unit behind.
  static void progress();
  int take_subscription();  // the subscriber received, or -1 when none is waiting
  void notify(int rank);
  void send(int rank, int tag, uint64_t value);
  std::vector<int> take_notices(bool discard);

  const MpiSession& session_;
  struct Pending;
  std::vector<Pending*> pending_;  // progress sends not yet completed
  // Commit notices. A waiting rank subscribes with every other rank; a rank answers each
  // subscription with one notice, at once when it committed units since it last told that
  // rank, else at its next commit. A notice names its sender, and its receiver subscribes
  // again to that rank while it still waits.
  uint64_t commits_ = 0;
  std::vector<uint64_t> told_;  // commits_ when each rank was last sent a notice
  std::vector<int> owed_;       // ranks whose subscription waits for this rank's next commit
  std::vector<Pending*> sent_;  // subscriptions and notices not yet completed
  int64_t messages_sent_ = 0, messages_received_ = 0;
};

}  // namespace svx
