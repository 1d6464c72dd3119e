#include "db/record_codec.h"

#include <fmt/format.h>
#include <lzo/lzo1x.h>
#include <zlib.h>

#include <cstring>
#include <mutex>
#include <string_view>

#include "core/error.h"

namespace svx::dbformat {

namespace {

void ensure_lzo_initialised() {
  static std::once_flag once;
  static int status = LZO_E_ERROR;
  std::call_once(once, [] { status = lzo_init(); });
  if (status != LZO_E_OK) {
    throw Error(fmt::format("lzo_init failed ({}): LZO library and headers disagree", status));
  }
}

std::string_view magic_text(const Magic& magic) {
  return {magic.data(), magic.size()};
}

// Printable form of a magic read from disk (may hold any bytes).
std::string printable(const Magic& magic) {
  std::string out;
  for (char c : magic) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7F) ? std::string(1, c) : fmt::format("\\x{:02x}", u);
  }
  return out;
}

}  // namespace

uint32_t crc32_of(std::span<const uint8_t> bytes, uint32_t crc) {
  return uint32_t(crc32_z(crc, bytes.data(), bytes.size()));
}

uint32_t record_crc(std::span<const uint8_t> header_first20, std::span<const uint8_t> stored) {
  return crc32_of(stored, crc32_of(header_first20));
}

std::vector<uint8_t> lzo_compress(std::span<const uint8_t> raw) {
  ensure_lzo_initialised();
  // One work buffer per thread: LZO1X-1 needs LZO1X_1_MEM_COMPRESS bytes of scratch per call.
  thread_local std::vector<unsigned char> work(LZO1X_1_MEM_COMPRESS);
  // LZO's documented worst case expansion for incompressible input.
  std::vector<uint8_t> out(raw.size() + raw.size() / 16 + 64 + 3);
  lzo_uint out_size = out.size();
  const int rc = lzo1x_1_compress(raw.data(), raw.size(), out.data(), &out_size, work.data());
  if (rc != LZO_E_OK) throw Error(fmt::format("lzo1x_1_compress failed ({})", rc));
  out.resize(out_size);
  return out;
}

std::vector<uint8_t> lzo_decompress(std::span<const uint8_t> stored, std::size_t raw_size) {
  ensure_lzo_initialised();
  std::vector<uint8_t> out(raw_size);
  lzo_uint out_size = out.size();
  // The _safe variant never writes past out_size or reads past the input: stored data is
  // untrusted (the CRC catches accidents, not malice).
  const int rc =
      lzo1x_decompress_safe(stored.data(), stored.size(), out.data(), &out_size, nullptr);
  if (rc != LZO_E_OK || out_size != raw_size) {
    throw FormatError(fmt::format(
        "LZO payload does not decompress to the {} bytes the record header says (LZO status {}, "
        "{} bytes produced)",
        raw_size, rc, out_size));
  }
  return out;
}

std::vector<uint8_t> encode_record(const Magic& magic, std::span<const uint8_t> payload,
                                   Compression compression) {
  if (payload.size() > UINT32_MAX) {
    throw Error(
        fmt::format("record payload of {} bytes exceeds the format's 4 GiB limit", payload.size()));
  }
  std::vector<uint8_t> compressed;
  Codec codec = Codec::kNone;
  if (compression == Compression::kIfSmaller && !payload.empty()) {
    compressed = lzo_compress(payload);
    if (compressed.size() < payload.size()) codec = Codec::kLzo1x1;
  }
  const std::span<const uint8_t> stored =
      codec == Codec::kLzo1x1 ? std::span<const uint8_t>(compressed) : payload;

  std::vector<uint8_t> record(kRecordHeaderSize + stored.size());
  uint8_t* h = record.data();
  std::memcpy(h + kRecordMagicOffset, magic.data(), magic.size());
  put_le16(h + kRecordMajorOffset, format_major(kFormatCurrent));
  put_le16(h + kRecordMinorOffset, format_minor(kFormatCurrent));
  put_le16(h + kRecordCodecOffset, uint16_t(codec));
  put_le16(h + kRecordReservedOffset, 0);
  put_le32(h + kRecordRawSizeOffset, uint32_t(payload.size()));
  put_le32(h + kRecordStoredSizeOffset, uint32_t(stored.size()));
  if (!stored.empty()) std::memcpy(h + kRecordHeaderSize, stored.data(), stored.size());
  reseal_record(record);
  return record;
}

RecordHeader parse_record_header(std::span<const uint8_t> record) {
  if (record.size() < kRecordHeaderSize) {
    throw FormatError(fmt::format("record too short: {} bytes, the record header alone is {}",
                                  record.size(), kRecordHeaderSize));
  }
  const uint8_t* h = record.data();
  RecordHeader header;
  std::memcpy(header.magic.data(), h + kRecordMagicOffset, header.magic.size());
  header.major = get_le16(h + kRecordMajorOffset);
  header.minor = get_le16(h + kRecordMinorOffset);
  header.codec = Codec(get_le16(h + kRecordCodecOffset));
  header.reserved = get_le16(h + kRecordReservedOffset);
  header.raw_size = get_le32(h + kRecordRawSizeOffset);
  header.stored_size = get_le32(h + kRecordStoredSizeOffset);
  header.crc = get_le32(h + kRecordCrcOffset);
  return header;
}

RecordHeader check_record(std::span<const uint8_t> record, const Magic& expected) {
  const RecordHeader header = parse_record_header(record);
  if (header.magic != expected) {
    throw FormatError(fmt::format("wrong record magic '{}' (expected '{}')",
                                  printable(header.magic), magic_text(expected)));
  }
  if (!is_known_major(header.major)) {
    throw FormatError(
        fmt::format("unknown format major version {}.{} (this svx reads major version {})",
                    header.major, header.minor, format_major(kFormatCurrent)));
  }
  const std::size_t held = record.size() - kRecordHeaderSize;
  if (header.stored_size > held) {
    throw FormatError(
        fmt::format("truncated record: header says {} stored payload bytes, the record holds {}",
                    header.stored_size, held));
  }
  if (header.stored_size < held) {
    throw FormatError(fmt::format(
        "record length mismatch: header says {} stored payload bytes, the record holds {}",
        header.stored_size, held));
  }
  const auto stored = record.subspan(kRecordHeaderSize);
  const uint32_t crc = record_crc(record.first(kRecordCrcOffset), stored);
  if (crc != header.crc) {
    throw FormatError(
        fmt::format("CRC-32 mismatch: stored 0x{:08x}, computed 0x{:08x}", header.crc, crc));
  }
  switch (header.codec) {
    case Codec::kNone:
      if (header.raw_size != header.stored_size) {
        throw FormatError(fmt::format("uncompressed record with raw size {} != stored size {}",
                                      header.raw_size, header.stored_size));
      }
      return header;
    case Codec::kLzo1x1:
      // LZO1X encodes at most 255 bytes of a run per byte of input: a larger raw size is a
      // damaged header, refused before it becomes an allocation (found by fuzz/fuzz_record).
      if (header.raw_size / 256 > header.stored_size + 4) {
        throw FormatError(
            fmt::format("LZO record with raw size {} cannot come from {} stored bytes",
                        header.raw_size, header.stored_size));
      }
      return header;
  }
  throw FormatError(fmt::format("unknown payload codec {}", uint16_t(header.codec)));
}

std::vector<uint8_t> decode_record(std::span<const uint8_t> record, const Magic& expected) {
  const RecordHeader header = check_record(record, expected);
  const auto stored = record.subspan(kRecordHeaderSize);
  if (header.codec == Codec::kNone) return {stored.begin(), stored.end()};
  return lzo_decompress(stored, header.raw_size);
}

void reseal_record(std::span<uint8_t> record) {
  if (record.size() < kRecordHeaderSize) return;
  const uint32_t crc = record_crc(std::span<const uint8_t>(record).first(kRecordCrcOffset),
                                  std::span<const uint8_t>(record).subspan(kRecordHeaderSize));
  put_le32(record.data() + kRecordCrcOffset, crc);
}

}  // namespace svx::dbformat
