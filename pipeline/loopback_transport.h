#pragma once
// The Transport between ranks that are threads of one process: a single-process build (one
// rank) and the tests that run several ranks side by side. A LoopbackHub is shared by the
// ranks; each thread talks through its own LoopbackTransport. When one rank fails, fail() makes
// every rank waiting in (or later entering) a collective throw, so no thread is left waiting.

#include <condition_variable>
#include <functional>
#include <mutex>

#include "core/error.h"
#include "pipeline/transport.h"

namespace svx {

// What a rank's collective throws after another rank failed.
class RankFailed : public Error {
 public:
  using Error::Error;
};

class LoopbackHub {
 public:
  explicit LoopbackHub(int ranks);
  int ranks() const { return ranks_; }
  // Wakes every waiting rank with an Error; later collectives throw at once.
  void fail();

 private:
  friend class LoopbackTransport;
  // Every rank deposits `value` (root's string / a rank's double); returns when all have.
  void collect(int rank, const std::function<void()>& deposit, const std::function<void()>& poll);

  const int ranks_;
  std::mutex mutex_;
  std::condition_variable changed_;
  uint64_t generation_ = 0;
  int arrived_ = 0;
  bool failed_ = false;
  std::string text_;
  std::vector<double> values_;
  std::vector<std::string> strings_;
  std::pair<uint64_t, uint64_t> progress_{0, 0};
  std::vector<uint64_t> commits_;  // units each rank committed (announce_commit)
};

class LoopbackTransport final : public Transport {
 public:
  LoopbackTransport(LoopbackHub& hub, int rank)
      : hub_(hub), rank_(rank), seen_(std::size_t(hub.ranks()), 0) {}
  int rank() const override { return rank_; }
  int size() const override { return hub_.ranks(); }
  std::string broadcast(const std::string& from_root) override;
  std::vector<double> gather(double value) override;
  // Every rank: they are threads of one process.
  std::vector<std::string> gather_on_root_node(const std::string& value) override;
  void barrier(const std::function<void()>& poll) override;
  void report_progress(uint64_t work, uint64_t resumed) override;
  std::pair<uint64_t, uint64_t> drain_progress() override;
  void check_peers() override;  // RankFailed once another rank's body threw
  void announce_commit() override;
  // RankFailed once another rank's body threw.
  std::vector<int> wait_for_commits(bool first, std::chrono::milliseconds timeout) override;
  void settle_commits() override {}

 private:
  LoopbackHub& hub_;
  int rank_;
  std::vector<uint64_t> seen_;  // each rank's commits when this rank was last told
};

// Runs `body` once per rank, each on its own thread with its own LoopbackTransport. When one
// throws, the others are released (their collectives throw RankFailed); after every thread has
// finished, the first exception that was not a RankFailed is rethrown.
void run_loopback_ranks(int ranks, const std::function<void(Transport&)>& body);

}  // namespace svx
