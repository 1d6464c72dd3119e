#include "pipeline/work_directory.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>

#include "core/durable_file.h"
#include "core/error.h"
#include "db/record_codec.h"
#include "pipeline/unit_queue.h"

namespace svx {
namespace fs = std::filesystem;

namespace {

// docs/FORMAT.md §11, little-endian throughout.
constexpr char kSegmentMagic[4] = {'S', 'V', 'X', 'S'};
constexpr char kRecordMagic[4] = {'S', 'V', 'X', 'R'};
constexpr char kIndexMagic[4] = {'S', 'V', 'X', 'I'};
constexpr std::size_t kSegmentHeaderBytes = 20;
constexpr std::size_t kRecordHeaderBytes = 56;

template <typename T>
void put(std::vector<uint8_t>& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(uint8_t(uint64_t(value) >> (8 * i)));
}
template <typename T>
T get(const uint8_t* p) {
  uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= uint64_t(p[i]) << (8 * i);
  return T(v);
}

std::vector<uint8_t> segment_header(uint32_t rank, uint32_t attempt) {
  std::vector<uint8_t> h(kSegmentMagic, kSegmentMagic + 4);
  put(h, uint16_t(kWorkLayoutVersion));
  put(h, uint16_t(0));
  put(h, rank);
  put(h, attempt);
  put(h, dbformat::crc32_of(h));
  return h;
}

std::vector<uint8_t> record_header(const WorkUnit& u, std::span<const uint8_t> payload) {
  std::vector<uint8_t> h(kRecordMagic, kRecordMagic + 4);
  put(h, int32_t(u.depth));
  put(h, int64_t(u.z));
  put(h, int64_t(u.y));
  put(h, int64_t(u.x_begin));
  put(h, int64_t(u.x_end));
  put(h, uint64_t(payload.size()));
  put(h, dbformat::crc32_of(payload));
  put(h, dbformat::crc32_of(h));
  return h;
}

struct RecordHeader {
  WorkUnit unit;
  uint64_t length = 0;
  uint32_t payload_crc = 0;
};

// A record header, or nothing when the bytes are not one (torn, damaged, not a record).
std::optional<RecordHeader> parse_record_header(const uint8_t* p) {
  if (std::memcmp(p, kRecordMagic, 4) != 0) return std::nullopt;
  if (dbformat::crc32_of(std::span(p, 52)) != get<uint32_t>(p + 52)) return std::nullopt;
  RecordHeader h;
  h.unit = WorkUnit{get<int32_t>(p + 4), get<int64_t>(p + 8), get<int64_t>(p + 16),
                    get<int64_t>(p + 24), get<int64_t>(p + 32)};
  h.length = get<uint64_t>(p + 40);
  h.payload_crc = get<uint32_t>(p + 48);
  return h;
}

// pread of exactly out.size() bytes; false at the end of the file; IoError on a failure.
bool read_at(int fd, std::span<uint8_t> out, uint64_t offset, const fs::path& path) {
  std::size_t done = 0;
  if (const int err = read_all_at(fd, out, offset, done))
    throw IoError(describe_errno(path.string(), "cannot read", err));
  return done == out.size();
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(Fd&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
  Fd& operator=(Fd&& o) noexcept {
    std::swap(fd_, o.fd_);
    return *this;
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

Fd open_read(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(describe_errno(path.string(), "cannot open", errno));
  return Fd(fd);
}

uint64_t size_of(int fd, const fs::path& path) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw IoError(describe_errno(path.string(), "cannot stat", errno));
  return uint64_t(st.st_size);
}

std::string segment_file(uint32_t rank, uint32_t attempt) {
  return fmt::format("r{}-a{}.seg", rank, attempt);
}

// "r<R>-a<A>.seg" → {R, A}.
std::optional<std::pair<uint32_t, uint32_t>> parse_segment_file(const std::string& name) {
  unsigned rank = 0, attempt = 0;
  char tail[8] = {};
  if (std::sscanf(name.c_str(), "r%u-a%u%7s", &rank, &attempt, tail) != 3) return std::nullopt;
  if (std::string(tail) != ".seg" || segment_file(rank, attempt) != name) return std::nullopt;
  return std::pair<uint32_t, uint32_t>{rank, attempt};
}

// The segments under `dir`, in (attempt, rank) order.
std::vector<WorkInspection::Segment> list_segments(const fs::path& dir) {
  std::vector<WorkInspection::Segment> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (const auto ra = parse_segment_file(name)) {
      WorkInspection::Segment s;
      s.file = name;
      s.rank = ra->first;
      s.attempt = ra->second;
      out.push_back(s);
    }
  }
  if (ec) throw IoError(describe_errno(dir.string(), "cannot list", ec.value()));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return std::pair(a.attempt, a.rank) < std::pair(b.attempt, b.rank);
  });
  return out;
}

}  // namespace

struct WorkDirectory::State {
  struct Location {
    std::size_t segment = 0;
    uint64_t offset = 0, length = 0;
  };
  struct Segment {
    std::string file;
    uint64_t walked = 0;  // this run's segments: read up to here
  };
  bool attached = false;
  uint32_t rank = 0, attempt = 0;
  std::vector<Segment> segments;
  std::map<WorkUnit, Location> units;
  // This rank's segment, opened on its first commit.
  int fd = -1;
  std::size_t own = 0;  // its index in segments
  uint64_t end = 0;
  bool broken = false;
  // Segments opened for reading, dropped at every refresh (a shared file system's cached view
  // of a file is renewed by opening it again).
  mutable std::map<std::size_t, Fd> readers;
  mutable std::mutex readers_mutex;  // load_unit from several threads

  ~State() {
    if (fd >= 0) ::close(fd);
  }
  std::size_t segment_index(const std::string& file) {
    for (std::size_t i = 0; i < segments.size(); ++i) {
      if (segments[i].file == file) return i;
    }
    segments.push_back({file, 0});
    return segments.size() - 1;
  }
};

WorkDirectory::WorkDirectory(fs::path root)
    : root_(std::move(root)), state_(std::make_unique<State>()) {}

WorkDirectory::~WorkDirectory() = default;

namespace {

fs::path segments_dir(const fs::path& root) {
  return root / "segments";
}

std::vector<uint8_t> read_whole_file_if_any(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return {};
  try {
    return read_whole_file(path);
  } catch (const IoError&) {
    return {};
  }
}

// Reads one record at `offset` of an open segment: {header, payload}, or nothing when the bytes
// there are not a complete record (torn tail, damaged header). `payload_checked`: its CRC holds.
struct ReadRecord {
  RecordHeader header;
  std::vector<uint8_t> payload;
  bool payload_checked = false;
};
std::optional<ReadRecord> read_record(int fd, uint64_t offset, uint64_t file_size,
                                      const fs::path& path, bool with_payload) {
  if (offset + kRecordHeaderBytes > file_size) return std::nullopt;
  uint8_t h[kRecordHeaderBytes];
  if (!read_at(fd, h, offset, path)) return std::nullopt;
  const auto header = parse_record_header(h);
  if (!header || header->length > file_size - offset - kRecordHeaderBytes) return std::nullopt;
  ReadRecord r;
  r.header = *header;
  if (with_payload) {
    r.payload.resize(std::size_t(header->length));
    if (!read_at(fd, r.payload, offset + kRecordHeaderBytes, path)) return std::nullopt;
    r.payload_checked = dbformat::crc32_of(r.payload) == header->payload_crc;
  }
  return r;
}

bool segment_header_ok(int fd, uint64_t file_size, const fs::path& path, uint32_t rank,
                       uint32_t attempt) {
  if (file_size < kSegmentHeaderBytes) return false;
  uint8_t h[kSegmentHeaderBytes];
  if (!read_at(fd, h, 0, path)) return false;
  const std::vector<uint8_t> want = segment_header(rank, attempt);
  return std::memcmp(h, want.data(), kSegmentHeaderBytes) == 0;
}

int plan_layout(const fs::path& root, nlohmann::json* plan_out) {
  const fs::path plan = root / "plan.json";
  std::error_code ec;
  if (!fs::exists(plan, ec)) return 0;
  const std::vector<uint8_t> bytes = read_whole_file(plan);
  nlohmann::json existing;
  try {
    existing = nlohmann::json::parse(bytes.begin(), bytes.end());
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(describe(plan.string(), std::string("unreadable: ") + e.what()));
  }
  const nlohmann::json* layout =
      existing.is_object() && existing.contains("work_layout") ? &existing["work_layout"] : nullptr;
  const int found = layout == nullptr ? 1 : layout->is_number_integer() ? layout->get<int>() : -1;
  if (plan_out) *plan_out = std::move(existing);
  return found;
}

}  // namespace

WorkInspection WorkDirectory::inspect() const {
  WorkInspection out;
  out.layout = plan_layout(root_, nullptr);
  if (out.layout != kWorkLayoutVersion) return out;
  const fs::path dir = segments_dir(root_);
  out.segments = list_segments(dir);
  std::map<WorkUnit, std::size_t> first;  // unit → index in out.units
  for (std::size_t s = 0; s < out.segments.size(); ++s) {
    WorkInspection::Segment& seg = out.segments[s];
    const fs::path path = dir / seg.file;
    std::optional<Fd> fd;
    try {
      fd.emplace(open_read(path));
    } catch (const IoError&) {
      continue;  // removed meanwhile
    }
    seg.bytes = size_of(fd->get(), path);
    if (!segment_header_ok(fd->get(), seg.bytes, path, seg.rank, seg.attempt)) {
      if (seg.bytes > 0) {
        out.damage.push_back(describe(path.string(), "torn or damaged segment header: ignored"));
      }
      continue;
    }
    uint64_t at = kSegmentHeaderBytes;
    seg.valid_bytes = at;
    while (at < seg.bytes) {
      const auto r = read_record(fd->get(), at, seg.bytes, path, true);
      if (!r) {
        out.damage.push_back(describe_at(
            path.string(), at,
            fmt::format("torn or damaged record, the last {} bytes ignored", seg.bytes - at)));
        break;
      }
      const uint64_t next = at + kRecordHeaderBytes + r->header.length;
      std::string bad;
      if (!r->payload_checked) {
        bad = "checksum mismatch";
      } else {
        try {
          const UnitFile u = parse_unit(r->payload, path.string(), UnitCrc::kAlreadyVerified);
          if (!(u.unit == r->header.unit)) bad = "holds " + to_string(u.unit);
        } catch (const Error& e) {
          bad = e.what();
        }
      }
      if (!bad.empty()) {
        out.damage.push_back(
            describe_at(path.string(), at, "unit " + to_string(r->header.unit) + ": " + bad));
      } else {
        ++seg.records;
        if (first.contains(r->header.unit)) {
          ++out.duplicates;
        } else {
          first.emplace(r->header.unit, out.units.size());
          out.units.push_back({r->header.unit, s, at, r->header.length});
        }
      }
      at = next;
      seg.valid_bytes = at;
    }
  }
  std::sort(out.units.begin(), out.units.end(),
            [](const auto& a, const auto& b) { return a.unit < b.unit; });
  return out;
}

std::size_t WorkDirectory::prepare(const nlohmann::json& fingerprint, bool restart,
                                   bool discard_other_build, std::vector<std::string>* notes) {
  const fs::path plan = root_ / "plan.json";
  std::error_code ec;
  // The level queues start afresh on every run (a resumed one skips what is committed).
  fs::remove_all(UnitQueue::folder(root_), ec);
  if (ec) throw IoError(describe_errno(root_.string(), "cannot reset the unit queues", ec.value()));
  fs::create_directories(UnitQueue::folder(root_), ec);
  if (ec)
    throw IoError(describe_errno(root_.string(), "cannot create the unit queues", ec.value()));
  nlohmann::json stored = fingerprint;
  stored["work_layout"] = kWorkLayoutVersion;
  bool resume = false;
  nlohmann::json existing;
  if (const int found = plan_layout(root_, &existing); found != 0) {
    // Another layout first: its units are never read, whatever else changed.
    if (found != kWorkLayoutVersion && !restart && !discard_other_build) {
      throw InputError(describe(
          root_.string(),
          fmt::format("work directory of layout version {}, this svx reads version {} only{}: its "
                      "checkpoints are not read; add --restart (or --overwrite) to discard them "
                      "and build afresh, or resume with the svx that started the build",
                      found < 0 ? std::string("?") : std::to_string(found), kWorkLayoutVersion,
                      found >= 0 && found < kWorkLayoutVersion ? " (written by an older svx)"
                      : found > kWorkLayoutVersion             ? " (written by a newer svx)"
                                                               : "")));
    }
    if (found == kWorkLayoutVersion && existing != stored && !restart && !discard_other_build) {
      std::string changed;
      for (const auto& [key, value] : fingerprint.items()) {
        if (!existing.contains(key) || existing[key] != value) {
          changed +=
              fmt::format("{}{}: was {}, now {}", changed.empty() ? "" : "; ", key,
                          existing.contains(key) ? existing[key].dump() : "absent", value.dump());
        }
      }
      throw InputError(describe(
          root_.string(),
          "holds the checkpoints of a different build (changed: " + changed +
              "): rerun the original command to resume it, or add --restart (or --overwrite) to "
              "discard it"));
    }
    resume = existing == stored && !restart;
  }
  // Without a plan of this build (none, another build, another layout, --restart): every
  // checkpoint goes, also those of an older layout ("units/").
  state_ = std::make_unique<State>();  // closes this process's segment of an earlier run
  // The run numbers go on past the last run's (also past a discarded directory's): a process of
  // a run before, were one still alive, never shares a segment name with this run.
  const std::vector<uint8_t> old_index = read_whole_file_if_any(root_ / "index");
  if (old_index.size() >= 12 && std::memcmp(old_index.data(), kIndexMagic, 4) == 0) {
    state_->attempt = get<uint32_t>(old_index.data() + 8);
  }
  WorkInspection found;
  if (resume) {
    found = inspect();
    if (notes) {
      for (const std::string& d : found.damage)
        notes->push_back(d + ": its unit will be built again");
    }
    // Segments that hold nothing to resume are not needed (no process of this run writes them).
    for (const WorkInspection::Segment& s : found.segments) {
      if (s.records == 0) fs::remove(segments_dir(root_) / s.file, ec);
    }
  } else {
    for (const char* old : {"units", "segments", "index"}) {
      fs::remove_all(root_ / old, ec);
      if (ec)
        throw IoError(describe_errno(root_.string(), "cannot discard old checkpoints", ec.value()));
    }
  }
  fs::create_directories(segments_dir(root_), ec);
  if (ec)
    throw IoError(describe_errno(root_.string(), "cannot create the work directory", ec.value()));
  if (!resume) {
    const std::string text = stored.dump(2) + "\n";
    write_file_atomically(plan,
                          std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  }
  write_index(found);
  state_->attached = true;
  return state_->units.size();
}

// The index (docs/FORMAT.md §11): this run's attempt number, then the committed units of the
// runs before.
void WorkDirectory::write_index(const WorkInspection& found) {
  uint32_t attempt = state_->attempt + 1;  // past a discarded directory's runs
  for (const WorkInspection::Segment& s : found.segments)
    attempt = std::max(attempt, s.attempt + 1);
  // Also past the segments removed above: never reuse a name an earlier run wrote.
  for (const WorkInspection::Segment& s : list_segments(segments_dir(root_))) {
    attempt = std::max(attempt, s.attempt + 1);
  }
  State& st = *state_;
  st.attempt = attempt;
  st.rank = 0;
  std::vector<std::size_t> used(found.segments.size(), SIZE_MAX);
  for (const WorkInspection::Unit& u : found.units) {
    if (used[u.segment] == SIZE_MAX) {
      used[u.segment] = st.segments.size();
      st.segments.push_back({found.segments[u.segment].file, 0});
    }
  }
  std::vector<uint8_t> b(kIndexMagic, kIndexMagic + 4);
  put(b, uint16_t(kWorkLayoutVersion));
  put(b, uint16_t(0));
  put(b, attempt);
  put(b, uint32_t(st.segments.size()));
  for (const State::Segment& s : st.segments) {
    const auto ra = parse_segment_file(s.file);
    put(b, ra->first);
    put(b, ra->second);
  }
  put(b, uint64_t(found.units.size()));
  for (const WorkInspection::Unit& u : found.units) {
    const State::Location loc{used[u.segment], u.offset, u.length};
    put(b, int32_t(u.unit.depth));
    put(b, int64_t(u.unit.z));
    put(b, int64_t(u.unit.y));
    put(b, int64_t(u.unit.x_begin));
    put(b, int64_t(u.unit.x_end));
    put(b, uint32_t(loc.segment));
    put(b, loc.offset);
    put(b, loc.length);
    st.units.emplace(u.unit, loc);
  }
  put(b, dbformat::crc32_of(b));
  write_file_atomically(root_ / "index", b);
}

void WorkDirectory::attach(int rank) {
  state_ = std::make_unique<State>();
  State& st = *state_;
  const fs::path path = root_ / "index";
  const std::vector<uint8_t> b = read_whole_file(path);
  auto bad = [&](const std::string& what) { return FormatError(describe(path.string(), what)); };
  if (b.size() < 20 || std::memcmp(b.data(), kIndexMagic, 4) != 0) throw bad("not a work index");
  if (dbformat::crc32_of(std::span(b).first(b.size() - 4)) !=
      get<uint32_t>(b.data() + b.size() - 4)) {
    throw bad("work index checksum mismatch");
  }
  if (get<uint16_t>(b.data() + 4) != kWorkLayoutVersion) throw bad("work index of another layout");
  st.attempt = get<uint32_t>(b.data() + 8);
  const uint32_t segments = get<uint32_t>(b.data() + 12);
  std::size_t at = 16;
  auto need = [&](std::size_t n) {
    if (at + n > b.size() - 4) throw bad("truncated work index");
  };
  for (uint32_t s = 0; s < segments; ++s) {
    need(8);
    st.segments.push_back(
        {segment_file(get<uint32_t>(b.data() + at), get<uint32_t>(b.data() + at + 4)), 0});
    at += 8;
  }
  need(8);
  const uint64_t count = get<uint64_t>(b.data() + at);
  at += 8;
  for (uint64_t i = 0; i < count; ++i) {
    need(56);
    const uint8_t* p = b.data() + at;
    const WorkUnit u{get<int32_t>(p), get<int64_t>(p + 4), get<int64_t>(p + 12),
                     get<int64_t>(p + 20), get<int64_t>(p + 28)};
    const State::Location loc{get<uint32_t>(p + 36), get<uint64_t>(p + 40), get<uint64_t>(p + 48)};
    if (loc.segment >= st.segments.size()) throw bad("work index names a segment it does not list");
    st.units.emplace(u, loc);
    at += 56;
  }
  st.rank = uint32_t(rank);
  st.attached = true;
}

void WorkDirectory::refresh() {
  State& st = *state_;
  st.readers.clear();
  for (const WorkInspection::Segment& s : list_segments(segments_dir(root_))) {
    if (s.attempt != st.attempt || (st.fd >= 0 && s.rank == st.rank)) continue;
    walk_segment(s.file, s.rank);
  }
}

void WorkDirectory::refresh_rank(int rank) {
  State& st = *state_;
  if (st.fd >= 0 && uint32_t(rank) == st.rank) return;  // its own units are known
  const std::string file = segment_file(uint32_t(rank), st.attempt);
  st.readers.erase(st.segment_index(file));
  walk_segment(file, uint32_t(rank));
}

void WorkDirectory::walk_segment(const std::string& file, uint32_t rank) {
  State& st = *state_;
  const std::size_t i = st.segment_index(file);
  const fs::path path = segments_dir(root_) / file;
  const Fd fd = open_read(path);
  const uint64_t size = size_of(fd.get(), path);
  uint64_t& at = st.segments[i].walked;
  if (at == 0) {
    if (!segment_header_ok(fd.get(), size, path, rank, st.attempt)) return;
    at = kSegmentHeaderBytes;
  }
  // Headers only: the payload's checksum is checked when the unit is loaded.
  while (const auto r = read_record(fd.get(), at, size, path, false)) {
    st.units.emplace(r->header.unit, State::Location{i, at, r->header.length});
    at += kRecordHeaderBytes + r->header.length;
  }
}

bool WorkDirectory::has_unit(const WorkUnit& unit) const {
  return state_->units.contains(unit);
}

std::size_t WorkDirectory::committed_units() const {
  return state_->units.size();
}

uint64_t WorkDirectory::largest_unit_bytes() const {
  uint64_t largest = 0;
  for (const auto& [unit, location] : state_->units) largest = std::max(largest, location.length);
  return largest;
}

void WorkDirectory::commit_unit(const UnitFile& unit) {
  State& st = *state_;
  if (!st.attached) throw Error("internal: work directory " + root_.string() + " not prepared");
  const fs::path dir = segments_dir(root_);
  const std::string file = segment_file(st.rank, st.attempt);
  const fs::path path = dir / file;
  if (st.broken) throw IoError(describe(path.string(), "an earlier write to this segment failed"));
  if (st.fd < 0) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(describe_errno(dir.string(), "cannot create", ec.value()));
    // O_EXCL: the name is this run's and this rank's alone.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(describe_errno(path.string(), "cannot create", errno));
    st.fd = fd;
    st.own = st.segment_index(file);
    const std::vector<uint8_t> header = segment_header(st.rank, st.attempt);
    if (const int err = write_all_at(fd, header, 0)) {
      st.broken = true;
      throw IoError(describe_errno(path.string(), "cannot write", err));
    }
    if (::fsync(fd) != 0) {
      st.broken = true;
      throw IoError(describe_errno(path.string(), "cannot sync", errno));
    }
    sync_directory(dir);
    st.end = kSegmentHeaderBytes;
  }
  const std::vector<uint8_t> payload = serialize_unit(unit);
  const std::vector<uint8_t> header = record_header(unit.unit, payload);
  // The record counts once it is complete and synced: a crash before leaves a torn tail that
  // every reader ignores, and this run never writes after a failed write. The payload goes
  // first: another rank reading the segment meanwhile (refresh) finds no header, or a header
  // whose payload is already in place.
  int err = write_all_at(st.fd, payload, st.end + header.size());
  if (err == 0) err = write_all_at(st.fd, header, st.end);
  if (err != 0) {
    st.broken = true;
    throw IoError(describe_errno(path.string(), "cannot write", err));
  }
  if (::fsync(st.fd) != 0) {
    st.broken = true;
    throw IoError(describe_errno(path.string(), "cannot sync", errno));
  }
  st.units.emplace(unit.unit, State::Location{st.own, st.end, payload.size()});
  st.end += header.size() + payload.size();
}

UnitFile WorkDirectory::load_unit(const WorkUnit& unit) const {
  const State& st = *state_;
  const auto it = st.units.find(unit);
  if (it == st.units.end()) {
    throw FormatError(describe(root_.string(), "unit " + to_string(unit) + " is not committed"));
  }
  const State::Location& loc = it->second;
  const fs::path path = segments_dir(root_) / st.segments[loc.segment].file;
  int fd = -1;
  {
    const std::lock_guard lock(st.readers_mutex);
    auto reader = st.readers.find(loc.segment);
    if (reader == st.readers.end()) reader = st.readers.emplace(loc.segment, open_read(path)).first;
    fd = reader->second.get();  // pread needs no lock
  }
  // Not value-initialised: the read fills every byte (zeroing it first was 9 % of an assembly).
  const std::size_t size = kRecordHeaderBytes + std::size_t(loc.length);
  const std::unique_ptr<uint8_t[]> buffer(new uint8_t[size]);
  const std::span<uint8_t> bytes(buffer.get(), size);
  auto damaged = [&](const std::string& what) {
    return FormatError(
        describe_at(path.string(), loc.offset, "unit " + to_string(unit) + ": " + what));
  };
  if (!read_at(fd, bytes, loc.offset, path)) throw damaged("truncated record");
  const auto header = parse_record_header(bytes.data());
  if (!header || !(header->unit == unit) || header->length != loc.length) {
    throw damaged("damaged record header");
  }
  const std::span<const uint8_t> payload = bytes.subspan(kRecordHeaderBytes);
  if (dbformat::crc32_of(payload) != header->payload_crc) {
    throw damaged("unit checksum mismatch (damaged)");
  }
  UnitFile u = parse_unit(payload, fmt::format("{} (record at byte {})", path.string(), loc.offset),
                          UnitCrc::kAlreadyVerified);
  if (!(u.unit == unit)) throw damaged("holds " + to_string(u.unit));
  return u;
}

bool WorkDirectory::remove_if_finished(const fs::path& output) const {
  std::error_code ec;
  if (!fs::exists(root_, ec) || !fs::is_regular_file(output, ec)) return false;
  const fs::path plan = root_ / "plan.json";
  if (fs::exists(plan, ec)) {
    const auto plan_time = fs::last_write_time(plan, ec);
    if (ec) return false;
    const auto output_time = fs::last_write_time(output, ec);
    if (ec || plan_time > output_time) return false;
  }
  fs::remove_all(root_, ec);
  if (ec)
    throw IoError(
        describe_errno(root_.string(), "cannot remove a finished build's leftovers", ec.value()));
  return true;
}

void WorkDirectory::remove() {
  state_ = std::make_unique<State>();
  std::error_code ec;
  fs::remove_all(root_, ec);
}

}  // namespace svx
