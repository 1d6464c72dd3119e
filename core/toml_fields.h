#pragma once

// Typed values out of a TOML document, for every configuration file svx reads (build jobs,
// svx-render scene files, synthetic scenes, raw sidecars). Every refusal is an InputError
// "SOURCE:LINE:COLUMN: CONTEXT: WHAT" that points at the offending node. Integers come from
// integer nodes only and within the range asked for (toml++ itself converts a float node such as
// 4e97 to an int64 without a range check, which is undefined behaviour).

#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>

namespace svx {

class TomlFields {
 public:
  // SOURCE names the document in messages (a file path, or a name such as "fuzz").
  explicit TomlFields(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  // Parses SOURCE as a file, or TEXT; a syntax error is reported at its line and column.
  toml::table parse_file() const;
  toml::table parse(std::string_view text) const;

  // "SOURCE:LINE:COLUMN".
  std::string where(const toml::source_region& region) const;
  std::string where(const toml::node& node) const { return where(node.source()); }

  // Throws InputError "SOURCE:LINE:COLUMN: CONTEXT: WHAT" (no "CONTEXT: " when it is empty).
  [[noreturn]] void fail(const toml::source_region& at, std::string_view context,
                         std::string_view what) const;
  [[noreturn]] void fail(const toml::node& at, std::string_view context,
                         std::string_view what) const {
    fail(at.source(), context, what);
  }

  // A key the document's reader does not know is a typo, not something to skip silently.
  void reject_unknown_keys(const toml::table& table, std::string_view context,
                           std::initializer_list<std::string_view> known) const;

  const toml::node& required(const toml::table& table, std::string_view context,
                             std::string_view key) const;

  double number(const toml::node& node, std::string_view context, std::string_view key) const;
  int64_t integer(const toml::node& node, std::string_view context, std::string_view key,
                  int64_t min = std::numeric_limits<int64_t>::min(),
                  int64_t max = std::numeric_limits<int64_t>::max()) const;
  bool boolean(const toml::node& node, std::string_view context, std::string_view key) const;
  std::string string(const toml::node& node, std::string_view context, std::string_view key,
                     std::string_view expected = "a string") const;
  // An array of exactly three numbers / integers in [min, max].
  std::array<double, 3> numbers3(const toml::node& node, std::string_view context,
                                 std::string_view key) const;
  std::array<int64_t, 3> integers3(const toml::node& node, std::string_view context,
                                   std::string_view key, int64_t min, int64_t max) const;

  // Optional keys: when TABLE holds KEY, reads it into OUT and returns true.
  bool optional(const toml::table& table, std::string_view context, std::string_view key,
                double& out) const;
  bool optional(const toml::table& table, std::string_view context, std::string_view key,
                float& out) const;
  bool optional(const toml::table& table, std::string_view context, std::string_view key,
                bool& out) const;
  bool optional(const toml::table& table, std::string_view context, std::string_view key,
                std::string& out, std::string_view expected = "a string") const;
  bool optional(const toml::table& table, std::string_view context, std::string_view key,
                int64_t& out, int64_t min = std::numeric_limits<int64_t>::min(),
                int64_t max = std::numeric_limits<int64_t>::max()) const;
  bool optional(const toml::table& table, std::string_view context, std::string_view key, int& out,
                int min = std::numeric_limits<int>::min(),
                int max = std::numeric_limits<int>::max()) const;

 private:
  std::string source_;
};

}  // namespace svx
