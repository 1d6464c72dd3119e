#include "pipeline/loopback_transport.h"

#include <chrono>
#include <exception>
#include <thread>

#include "core/error.h"

namespace svx {

LoopbackHub::LoopbackHub(int ranks)
    : ranks_(ranks),
      values_(std::size_t(ranks), 0.0),
      strings_(std::size_t(ranks)),
      commits_(std::size_t(ranks), 0) {
  if (ranks < 1) throw InputError("loopback transport: expected at least 1 rank");
}

void LoopbackHub::fail() {
  std::lock_guard lock(mutex_);
  failed_ = true;
  changed_.notify_all();
}

void LoopbackHub::collect(int, const std::function<void()>& deposit,
                          const std::function<void()>& poll) {
  std::unique_lock lock(mutex_);
  if (failed_) throw RankFailed("another rank of the build failed");
  deposit();
  const uint64_t generation = generation_;
  if (++arrived_ == ranks_) {
    arrived_ = 0;
    ++generation_;
    changed_.notify_all();
    return;
  }
  // The root polls (progress) while it waits; the others just wait.
  while (generation_ == generation && !failed_) {
    if (poll) {
      lock.unlock();
      poll();
      lock.lock();
      if (generation_ != generation || failed_) break;
      changed_.wait_for(lock, std::chrono::milliseconds(20));
    } else {
      changed_.wait(lock);
    }
  }
  if (generation_ == generation) throw RankFailed("another rank of the build failed");
}

std::string LoopbackTransport::broadcast(const std::string& from_root) {
  hub_.collect(rank_,
               [&] {
                 if (rank_ == 0) hub_.text_ = from_root;
               },
               {});
  std::string text;
  {
    std::lock_guard lock(hub_.mutex_);
    text = hub_.text_;
  }
  // Nobody may overwrite the text before every rank has read it.
  hub_.collect(rank_, [] {}, {});
  return text;
}

std::vector<double> LoopbackTransport::gather(double value) {
  hub_.collect(rank_, [&] { hub_.values_[std::size_t(rank_)] = value; }, {});
  std::vector<double> all;
  if (rank_ == 0) {
    std::lock_guard lock(hub_.mutex_);
    all = hub_.values_;
  }
  hub_.collect(rank_, [] {}, {});
  return all;
}

std::vector<std::string> LoopbackTransport::gather_on_root_node(const std::string& value) {
  hub_.collect(rank_, [&] { hub_.strings_[std::size_t(rank_)] = value; }, {});
  std::vector<std::string> all;
  if (rank_ == 0) {
    std::lock_guard lock(hub_.mutex_);
    all = hub_.strings_;
  }
  hub_.collect(rank_, [] {}, {});
  return all;
}

void LoopbackTransport::barrier(const std::function<void()>& poll) {
  hub_.collect(
      rank_, [] {}, poll);
  if (poll) poll();
}

void LoopbackTransport::report_progress(uint64_t work, uint64_t resumed) {
  std::lock_guard lock(hub_.mutex_);
  hub_.progress_.first += work;
  hub_.progress_.second += resumed;
}

void LoopbackTransport::check_peers() {
  std::lock_guard lock(hub_.mutex_);
  if (hub_.failed_) throw RankFailed("another rank of the build failed");
}

void LoopbackTransport::announce_commit() {
  std::lock_guard lock(hub_.mutex_);
  ++hub_.commits_[std::size_t(rank_)];
  hub_.changed_.notify_all();
}

std::vector<int> LoopbackTransport::wait_for_commits(bool, std::chrono::milliseconds timeout) {
  std::unique_lock lock(hub_.mutex_);
  std::vector<int> ranks;
  const auto told = [&] {
    for (int r = 0; r < hub_.ranks_; ++r) {
      if (r != rank_ && hub_.commits_[std::size_t(r)] != seen_[std::size_t(r)]) {
        seen_[std::size_t(r)] = hub_.commits_[std::size_t(r)];
        ranks.push_back(r);
      }
    }
    return hub_.failed_ || !ranks.empty();
  };
  hub_.changed_.wait_for(lock, timeout, told);
  if (hub_.failed_) throw RankFailed("another rank of the build failed");
  return ranks;
}

std::pair<uint64_t, uint64_t> LoopbackTransport::drain_progress() {
  std::lock_guard lock(hub_.mutex_);
  return std::exchange(hub_.progress_, {0, 0});
}

void run_loopback_ranks(int ranks, const std::function<void(Transport&)>& body) {
  LoopbackHub hub(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      LoopbackTransport transport(hub, r);
      try {
        body(transport);
      } catch (const RankFailed&) {
        // released because another rank failed: that one's exception is the cause
      } catch (...) {
        errors[std::size_t(r)] = std::current_exception();
        hub.fail();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace svx
