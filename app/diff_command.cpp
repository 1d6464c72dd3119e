// `svx diff A B`: whether two octree databases hold the same records, and if not, the first
// record (in key order) that differs. Berkeley DB files of the same content are not
// byte-identical (page layout and free space depend on the writing process, and each file
// carries a unique file id), so `cmp` and `sha256sum` cannot tell whether two builds agree;
// this command, or `svx info --verify`'s content CRC, can.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/commands.h"
#include "db/database_format.h"
#include "db/database_reader.h"
#include "db/record_codec.h"

namespace svx::app {
namespace {

struct DiffOptions {
  std::string a, b;
  bool json = false;
};

struct RecordDigest {
  std::vector<uint8_t> key;
  std::size_t size = 0;
  uint32_t crc = 0;
};

std::string describe(const std::vector<uint8_t>& key) {
  return dbformat::describe_key(key);
}

int diff_databases(const DiffOptions& o) {
  const DatabaseReader a(o.a), b(o.b);
  // A's records as (key, size, CRC-32 of the value), then B's walked against them in key order.
  std::vector<RecordDigest> left;
  a.for_each_record([&](std::span<const uint8_t> key, std::span<const uint8_t> value) {
    left.push_back({{key.begin(), key.end()}, value.size(), dbformat::crc32_of(value)});
    return true;
  });
  std::size_t i = 0, right_count = 0, differing = 0;
  std::string first;
  auto note = [&](std::string what) {
    if (differing++ == 0) first = std::move(what);
  };
  b.for_each_record([&](std::span<const uint8_t> key, std::span<const uint8_t> value) {
    ++right_count;
    const std::vector<uint8_t> k(key.begin(), key.end());
    while (i < left.size() && left[i].key < k) {
      note(describe(left[i].key) + ": only in " + o.a);
      ++i;
    }
    if (i < left.size() && left[i].key == k) {
      const uint32_t crc = dbformat::crc32_of(value);
      if (left[i].size != value.size() || left[i].crc != crc) {
        note(fmt::format("{}: the values differ ({} bytes, CRC-32 {:08x} vs {} bytes, {:08x})",
                         describe(k), left[i].size, left[i].crc, value.size(), crc));
      }
      ++i;
    } else {
      note(describe(k) + ": only in " + o.b);
    }
    return true;
  });
  for (; i < left.size(); ++i) note(describe(left[i].key) + ": only in " + o.a);

  if (o.json) {
    const nlohmann::json j = {
        {"a", o.a},
        {"b", o.b},
        {"records_a", left.size()},
        {"records_b", right_count},
        {"identical", differing == 0},
        {"differing_records", differing},
        {"first_difference", differing ? nlohmann::json(first) : nlohmann::json()}};
    std::printf("%s\n", j.dump(2).c_str());
  } else if (differing == 0) {
    std::printf(
        "%s and %s hold the same %zu records (file bytes may still differ: Berkeley DB "
        "page layout is not part of the content)\n",
        o.a.c_str(), o.b.c_str(), left.size());
  } else {
    std::printf("%s and %s differ in %zu records (%zu vs %zu records); the first: %s\n",
                o.a.c_str(), o.b.c_str(), differing, left.size(), right_count, first.c_str());
    const DatabaseHeader &ha = a.header(), &hb = b.header();
    if (ha.format_major != hb.format_major || ha.format_minor != hb.format_minor) {
      std::printf("note: format %u.%u vs %u.%u: every record's header holds the format version\n",
                  ha.format_major, ha.format_minor, hb.format_major, hb.format_minor);
    }
  }
  return differing == 0 ? 0 : 1;
}

}  // namespace

void register_diff_command(CLI::App& app) {
  auto o = std::make_shared<DiffOptions>();
  CLI::App* cmd = app.add_subcommand(
      "diff", "compare two octree databases record by record (exit 0: same content, 1: differ)");
  cmd->add_option("a", o->a, "first database (.svxdb)")->required()->check(CLI::ExistingFile);
  cmd->add_option("b", o->b, "second database (.svxdb)")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", o->json, "print JSON");
  cmd->callback([o] {
    const int rc = diff_databases(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace svx::app
