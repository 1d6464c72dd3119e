#pragma once
// Reads bricks off the render thread (ARCHITECTURE §4): worker threads take requested node keys,
// read the record from the Berkeley DB file through DatabaseReader (free-threaded, docs/FORMAT.md
// §2.5), check and LZO-decode it, and queue the decoded brick. The render thread only moves
// finished bricks into the cache and the backend's pool.
//
// request() replaces the queue of wanted keys (in priority order) each frame, so bricks no
// longer wanted are never read; keys in flight or finished but not yet taken are not queued
// twice.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

#include "core/node_key.h"
#include "core/split_brick.h"
#include "db/database_reader.h"

namespace svx::render {

struct LoadedBrick {
  NodeKey key;
  std::optional<SplitBrick> split;  // split databases
  std::optional<GridBrick> grid;    // grid (nearest/linear) databases
  // Its macro cells' (min, max) values (render/macro_ranges.h) for empty-space skipping, computed
  // by the loader thread that decoded it (off the render thread, in parallel).
  std::vector<uint16_t> ranges;
  // Why the brick could not be loaded: the database has no record under its key (kAbsent), or
  // the record is unreadable (kCorrupt: `error` says why — checksum, decoding, ...).
  enum class Failure : uint8_t { kNone, kAbsent, kCorrupt };
  Failure failure = Failure::kNone;
  std::string error;
  bool missing() const { return !split && !grid; }  // absent or unreadable
  // What a report says of a missing brick: "no brick record" or the record's error.
  std::string reason() const { return failure == Failure::kAbsent ? "no brick record" : error; }
};

struct LoaderCounters {
  uint64_t requested = 0;  // keys accepted into the queue
  uint64_t loaded = 0;     // bricks read and decoded
  uint64_t bytes = 0;      // decoded brick bytes (the on-disk layout, docs/FORMAT.md §4)
  uint64_t missing = 0;    // keys without a brick record
  uint64_t errors = 0;     // keys whose record is corrupt (checksum, decoding)
};

class BrickLoader {
 public:
  BrickLoader(const DatabaseReader& reader, int threads = 1);
  ~BrickLoader();
  BrickLoader(const BrickLoader&) = delete;
  BrickLoader& operator=(const BrickLoader&) = delete;

  void request(const std::vector<NodeKey>& wanted);
  // Finished bricks, the first `max` in the order they finished (the rest stay, neither taken
  // nor queued again); with `wait`, blocks until at least one is ready (or nothing is pending).
  std::vector<LoadedBrick> take(bool wait, std::size_t max = SIZE_MAX);
  // Finished bricks not taken yet.
  std::size_t ready() const;
  // Keys queued or being read.
  std::size_t pending() const;
  LoaderCounters counters() const;

 private:
  void run();

  const DatabaseReader& reader_;
  const bool split_;
  mutable std::mutex mutex_;
  std::condition_variable work_;
  std::condition_variable done_;
  std::deque<NodeKey> queue_;
  std::unordered_set<NodeKey, NodeKeyHash> outstanding_;  // in flight or finished, not taken
  std::size_t in_flight_ = 0;
  std::deque<LoadedBrick> finished_;  // in the order they finished
  LoaderCounters counters_;
  bool stop_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace svx::render
