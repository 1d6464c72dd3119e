#include "render/brick_loader.h"

#include <algorithm>
#include <exception>

#include "render/macro_ranges.h"

namespace svx::render {

BrickLoader::BrickLoader(const DatabaseReader& reader, int threads)
    : reader_(reader), split_(reader.header().reconstruction == Reconstruction::kSplit) {
  for (int i = 0; i < (threads < 1 ? 1 : threads); ++i) threads_.emplace_back([this] { run(); });
}

BrickLoader::~BrickLoader() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_.notify_all();
  for (auto& t : threads_) t.join();
}

void BrickLoader::request(const std::vector<NodeKey>& wanted) {
  {
    std::lock_guard lock(mutex_);
    // Keys dropped from the queue are no longer outstanding.
    for (const NodeKey& k : queue_) outstanding_.erase(k);
    queue_.clear();
    for (const NodeKey& k : wanted) {
      if (!outstanding_.insert(k).second) continue;
      queue_.push_back(k);
      ++counters_.requested;
    }
  }
  work_.notify_all();
}

std::vector<LoadedBrick> BrickLoader::take(bool wait, std::size_t max) {
  std::unique_lock lock(mutex_);
  if (wait)
    done_.wait(lock, [&] { return !finished_.empty() || (queue_.empty() && in_flight_ == 0); });
  std::vector<LoadedBrick> out;
  const std::size_t n = std::min(max, finished_.size());
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    outstanding_.erase(finished_.front().key);
    out.push_back(std::move(finished_.front()));
    finished_.pop_front();
  }
  return out;
}

std::size_t BrickLoader::ready() const {
  std::lock_guard lock(mutex_);
  return finished_.size();
}

std::size_t BrickLoader::pending() const {
  std::lock_guard lock(mutex_);
  return queue_.size() + in_flight_;
}

LoaderCounters BrickLoader::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

void BrickLoader::run() {
  for (;;) {
    NodeKey key;
    {
      std::unique_lock lock(mutex_);
      work_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      key = queue_.front();
      queue_.pop_front();
      ++in_flight_;
    }
    LoadedBrick b;
    b.key = key;
    uint64_t bytes = 0;
    // A corrupt record must not kill the thread; it is reported with its error (the renderer
    // draws a stand-in and says so in its stats, svx-render fails).
    try {
      if (split_) {
        b.split = reader_.split_brick(key);
        if (b.split) bytes = b.split->count() * (4 + 2 * ((reader_.header().value_bits + 7) / 8));
      } else {
        b.grid = reader_.grid_brick(key);
        if (b.grid) bytes = b.grid->count() * ((reader_.header().value_bits + 7) / 8);
      }
      if (b.missing()) {
        b.failure = LoadedBrick::Failure::kAbsent;
      } else {
        const int s = reader_.header().brick_size;
        const uint64_t e = uint64_t(range_edge(s));
        b.ranges.resize(std::size_t(e * e * e * 2));
        if (b.split) {
          split_ranges(b.split->front().data(), b.split->back().data(), s, b.ranges.data());
        } else {
          grid_ranges(b.grid->values().data(), s, b.ranges.data());
        }
      }
    } catch (const std::exception& e) {
      b.split.reset();
      b.grid.reset();
      b.failure = LoadedBrick::Failure::kCorrupt;
      b.error = e.what();
      if (b.error.empty()) b.error = "unreadable record";
    }
    {
      std::lock_guard lock(mutex_);
      --in_flight_;
      if (b.missing()) {
        ++(b.failure == LoadedBrick::Failure::kAbsent ? counters_.missing : counters_.errors);
      } else {
        ++counters_.loaded;
        counters_.bytes += bytes;
      }
      finished_.push_back(std::move(b));
    }
    done_.notify_all();
  }
}

}  // namespace svx::render
