#include "io/inflate_index.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <limits>
#include <mutex>
#include <vector>

#include "core/error.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

constexpr int kAutoDetectWindowBits = 15 + 32;  // zlib or gzip header, detected by zlib
constexpr int kRawWindowBits = -15;             // bare deflate, used after a checkpoint
constexpr std::size_t kInputChunk = 256 * 1024;
constexpr std::size_t kDiscardChunk = 64 * 1024;

struct Checkpoint {
  uint64_t out = 0;  // uncompressed offset of the block boundary
  uint64_t in = 0;   // compressed bytes consumed (relative to the range) at the boundary
  int bits = 0;      // unused bits of the last consumed byte, still to be decoded
  std::vector<unsigned char> window;  // up to 32 KiB of output before `out`
};

}  // namespace

struct InflateIndex::Impl {
  FileByteSource file;
  uint64_t range_offset;
  uint64_t range_length;
  bool gzip = false;
  std::size_t max_checkpoints;
  uint64_t spacing;

  mutable std::mutex mutex;
  // Everything below is the single decoder and its index, guarded by mutex.
  std::vector<Checkpoint> checkpoints;  // sorted by out
  std::optional<uint64_t> total_size;

  z_stream strm{};
  bool strm_initialised = false;
  bool cursor_valid = false;  // strm is positioned at cursor_out and may continue
  bool raw = false;           // decoder restored from a checkpoint: trailers are ours to skip
  bool ended = false;         // the last member has been decoded
  bool from_start = false;    // the decoder has run from byte 0 without a restart
  bool verified = false;      // a pass from byte 0 reached the end: every check value matched
  uint64_t cursor_out = 0;    // uncompressed bytes before the decoder's next output byte
  uint64_t in_next = 0;       // relative offset of the next compressed byte to load
  std::vector<unsigned char> input = std::vector<unsigned char>(kInputChunk);
  std::vector<unsigned char> discard = std::vector<unsigned char>(kDiscardChunk);

  Impl(std::string path, uint64_t offset, uint64_t length, const InflateIndexOptions& options)
      : file(std::move(path)),
        range_offset(offset),
        range_length(length),
        max_checkpoints(std::max<std::size_t>(options.max_checkpoints, 2)),
        spacing(std::max<uint64_t>(
            {options.min_spacing, options.size_hint / max_checkpoints, uint64_t{1}})) {}

  ~Impl() {
    if (strm_initialised) inflateEnd(&strm);
  }

  uint64_t consumed() const { return in_next - strm.avail_in; }
  uint64_t absolute(uint64_t relative) const { return range_offset + relative; }

  [[noreturn]] void fail(uint64_t relative_in, const std::string& what) const {
    throw InputError(describe_at(file.path(), absolute(relative_in), what));
  }

  void check_zlib(int ret, const char* call) const {
    if (ret == Z_MEM_ERROR) throw std::bad_alloc();
    if (ret != Z_OK) {
      fail(consumed(), fmt::format("zlib {} failed ({})", call, ret));
    }
  }

  void reset(int window_bits) {
    if (!strm_initialised) {
      strm = z_stream{};
      check_zlib(inflateInit2(&strm, window_bits), "inflateInit2");
      strm_initialised = true;
    } else {
      check_zlib(inflateReset2(&strm, window_bits), "inflateReset2");
    }
    strm.avail_in = 0;
    strm.next_in = input.data();
  }

  void start_at_beginning() {
    cursor_valid = false;
    in_next = 0;
    reset(kAutoDetectWindowBits);
    raw = false;
    ended = false;
    from_start = true;
    cursor_out = 0;
    cursor_valid = true;
  }

  void start_at(const Checkpoint& cp) {
    cursor_valid = false;
    in_next = cp.in - (cp.bits ? 1 : 0);
    reset(kRawWindowBits);
    if (cp.bits) {
      // The boundary falls inside a byte: feed its high, not yet decoded bits.
      std::byte partial;
      file.read_at(absolute(in_next), std::span(&partial, 1));
      ++in_next;
      const int byte = std::to_integer<int>(partial);
      check_zlib(inflatePrime(&strm, cp.bits, byte >> (8 - cp.bits)), "inflatePrime");
    }
    if (!cp.window.empty()) {
      check_zlib(inflateSetDictionary(&strm, cp.window.data(), static_cast<uInt>(cp.window.size())),
                 "inflateSetDictionary");
    }
    raw = true;
    ended = false;
    from_start = false;  // what came before the checkpoint is not covered by this pass's checks
    cursor_out = cp.out;
    cursor_valid = true;
  }

  // Loads the next chunk of compressed input when the decoder has used up the last one.
  bool refill() {
    if (strm.avail_in > 0) return true;
    if (in_next >= range_length) return false;
    const std::size_t n =
        static_cast<std::size_t>(std::min<uint64_t>(input.size(), range_length - in_next));
    file.read_at(absolute(in_next), std::span(reinterpret_cast<std::byte*>(input.data()), n));
    in_next += n;
    strm.next_in = input.data();
    strm.avail_in = static_cast<uInt>(n);
    return true;
  }

  void maybe_checkpoint() {
    // data_type: bit 7 = stopped at a block boundary (or just after the header), bit 6 = the
    // last block is being decoded (after it comes the trailer, not a block: nothing to resume).
    if ((strm.data_type & 128) == 0 || (strm.data_type & 64) != 0) return;
    const uint64_t last = checkpoints.empty() ? 0 : checkpoints.back().out;
    if (cursor_out < last + spacing) return;
    Checkpoint cp;
    cp.out = cursor_out;
    cp.in = consumed();
    cp.bits = strm.data_type & 7;
    cp.window.resize(32768);
    uInt length = static_cast<uInt>(cp.window.size());
    check_zlib(inflateGetDictionary(&strm, cp.window.data(), &length), "inflateGetDictionary");
    cp.window.resize(length);
    cp.window.shrink_to_fit();
    checkpoints.push_back(std::move(cp));
    if (checkpoints.size() > max_checkpoints) {
      // Keep every other checkpoint: the index stays bounded, resumption gets twice as far.
      std::size_t kept = 0;
      for (std::size_t i = 1; i < checkpoints.size(); i += 2) {
        checkpoints[kept++] = std::move(checkpoints[i]);
      }
      checkpoints.resize(kept);
      spacing *= 2;
    }
  }

  // Called after Z_STREAM_END: skips the member's trailer if zlib did not, and continues with
  // the next gzip member if one follows.
  void finish_member() {
    uint64_t pos = consumed();
    if (raw) pos += gzip ? 8 : 4;  // gzip: CRC32 + ISIZE; zlib: Adler-32
    strm.avail_in = 0;
    in_next = std::min(pos, range_length);
    if (gzip && refill() && strm.avail_in >= 2 && strm.next_in[0] == 0x1f &&
        strm.next_in[1] == 0x8b) {
      const uInt keep = strm.avail_in;
      const Bytef* next = strm.next_in;
      check_zlib(inflateReset2(&strm, kAutoDetectWindowBits), "inflateReset2");
      strm.avail_in = keep;
      strm.next_in = const_cast<Bytef*>(next);
      raw = false;
      return;
    }
    ended = true;
    total_size = cursor_out;
    // zlib itself compared each member's CRC-32 and ISIZE (gzip) or Adler-32 (zlib) when it
    // decoded the member from its header; a pass from byte 0 did so for every member.
    if (from_start) verified = true;
  }

  // Decodes the next n bytes into dst (or discards them when dst is null). Returns the count,
  // which is n unless stop_at_end and the stream ended first.
  std::size_t produce(unsigned char* dst, std::size_t n, bool stop_at_end = false) {
    std::size_t done = 0;
    while (done < n) {
      if (ended) {
        if (stop_at_end) break;
        fail(consumed(), fmt::format("compressed data end after {} uncompressed bytes, expected at "
                                     "least {}",
                                     cursor_out, cursor_out + (n - done)));
      }
      if (!refill()) {
        fail(range_length,
             fmt::format("compressed data end early (truncated?): decoded {} bytes, expected at "
                         "least {} more",
                         cursor_out, n - done));
      }
      unsigned char* out = dst ? dst + done : discard.data();
      const std::size_t want = dst ? n - done : std::min(n - done, discard.size());
      strm.next_out = out;
      strm.avail_out =
          static_cast<uInt>(std::min<std::size_t>(want, std::numeric_limits<uInt>::max()));
      const uInt before = strm.avail_out;
      const int ret = inflate(&strm, Z_BLOCK);
      const std::size_t got = before - strm.avail_out;
      cursor_out += got;
      done += got;
      switch (ret) {
        case Z_OK:
          maybe_checkpoint();
          break;
        case Z_STREAM_END:
          finish_member();
          break;
        case Z_BUF_ERROR:
          // No progress: only legitimate when input ran out, which refill() handles next turn.
          if (strm.avail_in > 0 && strm.avail_out > 0) {
            fail(consumed(), "zlib made no progress decoding the compressed data");
          }
          break;
        case Z_MEM_ERROR:
          throw std::bad_alloc();
        default:
          fail(consumed(), fmt::format("corrupt {} data: {}", gzip ? "gzip" : "zlib",
                                       strm.msg ? strm.msg : "inflate error"));
      }
    }
    return done;
  }

  void read(uint64_t offset, std::span<std::byte> dst) {
    if (dst.empty()) return;
    if (total_size && offset + dst.size() > *total_size) {
      throw InputError(describe(
          file.path(), fmt::format("read of uncompressed bytes [{}, {}) is past the end of the "
                                   "compressed data, which hold {} bytes",
                                   offset, offset + dst.size(), *total_size)));
    }
    // Resume from whichever is closest before offset: the live decoder or a checkpoint.
    auto after = std::upper_bound(checkpoints.begin(), checkpoints.end(), offset,
                                  [](uint64_t o, const Checkpoint& cp) { return o < cp.out; });
    const Checkpoint* best = after == checkpoints.begin() ? nullptr : &*(after - 1);
    const bool cursor_usable = cursor_valid && !ended && cursor_out <= offset;
    if (!(cursor_usable && (!best || cursor_out >= best->out))) {
      if (best) {
        start_at(*best);
      } else {
        start_at_beginning();
      }
    }
    try {
      while (cursor_out < offset) {
        produce(nullptr,
                static_cast<std::size_t>(std::min<uint64_t>(offset - cursor_out, discard.size())));
      }
      produce(reinterpret_cast<unsigned char*>(dst.data()), dst.size());
    } catch (...) {
      cursor_valid = false;  // the decoder state is unknown now; the next read restarts
      throw;
    }
  }
};

InflateIndex::InflateIndex(std::string path, uint64_t offset, uint64_t length,
                           InflateIndexOptions options)
    : impl_(std::make_unique<Impl>(std::move(path), offset, length, options)) {
  const std::string& p = impl_->file.path();
  const uint64_t file_size = impl_->file.size();
  if (length == kToEndOfFile) {
    length = offset <= file_size ? file_size - offset : 0;
    impl_->range_length = length;
  }
  if (offset > file_size || length > file_size - offset) {
    throw InputError(describe(p, fmt::format("compressed data [{}, {}) extend past the end of the "
                                             "file ({} bytes)",
                                             offset, offset + length, file_size)));
  }
  if (length < 2) {
    throw InputError(describe_at(p, offset, "expected gzip or zlib data, found end of file"));
  }
  std::array<std::byte, 2> magic{};
  impl_->file.read_at(offset, magic);
  const unsigned b0 = std::to_integer<unsigned>(magic[0]);
  const unsigned b1 = std::to_integer<unsigned>(magic[1]);
  if (b0 == 0x1f && b1 == 0x8b) {
    impl_->gzip = true;
  } else if ((b0 & 0x0f) == 8 && ((b0 << 8) | b1) % 31 == 0) {
    impl_->gzip = false;
  } else {
    throw InputError(describe_at(
        p, offset,
        fmt::format("expected gzip (1f 8b) or zlib (78 ..) data, found bytes {:02x} {:02x}", b0,
                    b1)));
  }
}

InflateIndex::~InflateIndex() = default;

void InflateIndex::read(uint64_t uncompressed_offset, std::span<std::byte> dst) const {
  std::lock_guard lock(impl_->mutex);
  impl_->read(uncompressed_offset, dst);
}

const std::string& InflateIndex::path() const {
  return impl_->file.path();
}

bool InflateIndex::is_gzip() const {
  return impl_->gzip;
}

std::optional<uint64_t> InflateIndex::uncompressed_size() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->total_size;
}

uint64_t InflateIndex::max_size() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->total_size ? *impl_->total_size : max_inflated_bytes(impl_->range_length);
}

void InflateIndex::verify() const {
  std::lock_guard lock(impl_->mutex);
  Impl& s = *impl_;
  if (s.verified) return;
  // Continue the live pass if it runs from byte 0, else start one: checkpoints past the last one
  // are recorded on the way, so the pass also completes the index.
  if (!(s.cursor_valid && s.from_start && !s.ended)) s.start_at_beginning();
  try {
    while (!s.ended) s.produce(nullptr, s.discard.size(), /*stop_at_end=*/true);
  } catch (...) {
    s.cursor_valid = false;
    throw;
  }
}

uint64_t InflateIndex::scan_to_end() const {
  std::lock_guard lock(impl_->mutex);
  Impl& s = *impl_;
  if (!s.total_size) {
    // Continue from the furthest point known and decode until the stream ends.
    if (!s.cursor_valid || s.ended ||
        (!s.checkpoints.empty() && s.checkpoints.back().out > s.cursor_out)) {
      if (s.checkpoints.empty()) {
        s.start_at_beginning();
      } else {
        s.start_at(s.checkpoints.back());
      }
    }
    try {
      while (!s.ended) s.produce(nullptr, s.discard.size(), /*stop_at_end=*/true);
    } catch (...) {
      s.cursor_valid = false;
      throw;
    }
  }
  return *s.total_size;
}

std::size_t InflateIndex::checkpoint_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->checkpoints.size();
}

uint64_t InflateIndex::spacing() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->spacing;
}

}  // namespace svx
