#include "pipeline/unit_file.h"

#include <fmt/format.h>

#include <cstring>

#include "core/error.h"
#include "db/record_codec.h"

namespace svx {
namespace {

constexpr char kMagic[4] = {'S', 'V', 'X', 'U'};
constexpr uint16_t kVersion = kUnitFileVersion;

class Writer {
 public:
  std::vector<uint8_t> bytes;
  template <typename T>
  void put(T value) {
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      bytes.push_back(uint8_t(uint64_t(value) >> (8 * i)));
    }
  }
  void put_bytes(std::span<const uint8_t> data) {
    bytes.insert(bytes.end(), data.begin(), data.end());
  }
};

class Reader {
 public:
  Reader(std::span<const uint8_t> bytes, const std::string& path) : bytes_(bytes), path_(path) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= uint64_t(bytes_[at_ + i]) << (8 * i);
    at_ += sizeof(T);
    return T(v);
  }
  std::span<const uint8_t> take(std::size_t n) {
    need(n);
    const auto out = bytes_.subspan(at_, n);
    at_ += n;
    return out;
  }
  std::size_t at() const { return at_; }

 private:
  void need(std::size_t n) const {
    if (at_ + n > bytes_.size()) {
      throw FormatError(describe_at(path_, at_, "truncated unit file"));
    }
  }
  std::span<const uint8_t> bytes_;
  const std::string& path_;
  std::size_t at_ = 0;
};

}  // namespace

std::vector<uint8_t> serialize_unit(const UnitFile& u) {
  Writer w;
  std::size_t size = 68 + 8 * u.histogram.size() + 10 * u.label_counts.size();
  for (const UnitRecord& r : u.records) size += 18 + r.bytes.size();
  w.bytes.reserve(size);
  w.put_bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(kMagic), 4));
  w.put(kVersion);
  w.put(uint16_t(0));
  w.put(int32_t(u.unit.depth));
  w.put(int64_t(u.unit.z));
  w.put(int64_t(u.unit.y));
  w.put(int64_t(u.unit.x_begin));
  w.put(int64_t(u.unit.x_end));
  w.put(uint32_t(u.records.size()));
  w.put(uint32_t(u.histogram.size()));
  for (uint64_t c : u.histogram) w.put(c);
  w.put(uint32_t(u.label_counts.size()));
  for (const auto& [value, voxels] : u.label_counts) {
    w.put(value);
    w.put(voxels);
  }
  for (const UnitRecord& r : u.records) {
    w.put(uint8_t(r.kind));
    w.put(uint8_t(r.key.depth));
    w.put(r.key.x);
    w.put(r.key.y);
    w.put(r.key.z);
    w.put(uint32_t(r.bytes.size()));
    w.put_bytes(r.bytes);
  }
  w.put(dbformat::crc32_of(w.bytes));
  return std::move(w.bytes);
}

UnitFile parse_unit(std::span<const uint8_t> bytes, const std::string& path, UnitCrc crc) {
  if (bytes.size() < 4 + 4 || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    throw FormatError(describe(path, "not an svx unit file (no SVXU magic)"));
  }
  const uint32_t stored_crc = dbformat::get_le32(bytes.data() + bytes.size() - 4);
  if (crc == UnitCrc::kVerify && dbformat::crc32_of(bytes.first(bytes.size() - 4)) != stored_crc) {
    throw FormatError(describe(path, "unit file checksum mismatch (damaged or truncated)"));
  }
  Reader r(bytes.first(bytes.size() - 4), path);
  r.take(4);
  if (const auto version = r.get<uint16_t>(); version != kVersion) {
    throw FormatError(describe(
        path,
        fmt::format("unit file version {} (expected {}): a checkpoint of another svx version; "
                    "rerun with --restart",
                    version, kVersion)));
  }
  r.get<uint16_t>();
  UnitFile u;
  u.unit.depth = r.get<int32_t>();
  u.unit.z = r.get<int64_t>();
  u.unit.y = r.get<int64_t>();
  u.unit.x_begin = r.get<int64_t>();
  u.unit.x_end = r.get<int64_t>();
  const uint32_t count = r.get<uint32_t>();
  const uint32_t bins = r.get<uint32_t>();
  u.histogram.resize(bins);
  for (auto& c : u.histogram) c = r.get<uint64_t>();
  const uint32_t labels = r.get<uint32_t>();
  if (labels > 65536u) {
    throw FormatError(
        describe_at(path, r.at() - 4, fmt::format("{} labels (at most 65536)", labels)));
  }
  u.label_counts.resize(labels);
  for (auto& [value, voxels] : u.label_counts) {
    value = r.get<uint16_t>();
    voxels = r.get<uint64_t>();
  }
  u.records.resize(count);
  for (UnitRecord& rec : u.records) {
    rec.kind = RecordKind(r.get<uint8_t>());
    rec.key.depth = r.get<uint8_t>();
    rec.key.x = r.get<uint32_t>();
    rec.key.y = r.get<uint32_t>();
    rec.key.z = r.get<uint32_t>();
    const uint32_t length = r.get<uint32_t>();
    const auto data = r.take(length);
    rec.bytes.assign(data.begin(), data.end());
  }
  return u;
}

}  // namespace svx
