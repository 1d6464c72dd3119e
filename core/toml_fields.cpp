#include "core/toml_fields.h"

#include <fmt/format.h>

#include "core/error.h"

namespace svx {

toml::table TomlFields::parse_file() const {
  try {
    return toml::parse_file(source_);
  } catch (const toml::parse_error& e) {
    fail(e.source(), "", fmt::format("invalid TOML: {}", e.description()));
  }
}

toml::table TomlFields::parse(std::string_view text) const {
  try {
    return toml::parse(text, source_);
  } catch (const toml::parse_error& e) {
    fail(e.source(), "", fmt::format("invalid TOML: {}", e.description()));
  }
}

std::string TomlFields::where(const toml::source_region& region) const {
  return fmt::format("{}:{}:{}", source_, region.begin.line, region.begin.column);
}

void TomlFields::fail(const toml::source_region& at, std::string_view context,
                      std::string_view what) const {
  throw InputError(context.empty() ? fmt::format("{}: {}", where(at), what)
                                   : fmt::format("{}: {}: {}", where(at), context, what));
}

void TomlFields::reject_unknown_keys(const toml::table& table, std::string_view context,
                                     std::initializer_list<std::string_view> known) const {
  for (auto&& [key, node] : table) {
    bool ok = false;
    std::string list;
    for (std::string_view k : known) {
      ok = ok || key.str() == k;
      list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
    }
    if (!ok) {
      fail(key.source(), context,
           fmt::format("unknown key '{}' (expected one of: {})", key.str(), list));
    }
  }
}

const toml::node& TomlFields::required(const toml::table& table, std::string_view context,
                                       std::string_view key) const {
  const toml::node* node = table.get(key);
  if (node == nullptr) fail(table.source(), context, fmt::format("missing key '{}'", key));
  return *node;
}

double TomlFields::number(const toml::node& node, std::string_view context,
                          std::string_view key) const {
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
  fail(node, context, fmt::format("'{}' must be a number", key));
}

int64_t TomlFields::integer(const toml::node& node, std::string_view context, std::string_view key,
                            int64_t min, int64_t max) const {
  const auto* v = node.as_integer();
  if (v == nullptr) fail(node, context, fmt::format("'{}' must be an integer", key));
  if (v->get() < min || v->get() > max) {
    if (max == std::numeric_limits<int64_t>::max()) {
      fail(node, context, fmt::format("'{}' must be an integer ≥ {}, not {}", key, min, v->get()));
    }
    fail(node, context,
         fmt::format("'{}' must be an integer in [{}, {}], not {}", key, min, max, v->get()));
  }
  return v->get();
}

bool TomlFields::boolean(const toml::node& node, std::string_view context,
                         std::string_view key) const {
  if (const auto* v = node.as_boolean()) return v->get();
  fail(node, context, fmt::format("'{}' must be true or false", key));
}

std::string TomlFields::string(const toml::node& node, std::string_view context,
                               std::string_view key, std::string_view expected) const {
  if (const auto* v = node.as_string()) return v->get();
  fail(node, context, fmt::format("'{}' must be {}", key, expected));
}

std::array<double, 3> TomlFields::numbers3(const toml::node& node, std::string_view context,
                                           std::string_view key) const {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 3) {
    fail(node, context, fmt::format("'{}' must be an array of 3 numbers", key));
  }
  return {number((*a)[0], context, key), number((*a)[1], context, key),
          number((*a)[2], context, key)};
}

std::array<int64_t, 3> TomlFields::integers3(const toml::node& node, std::string_view context,
                                             std::string_view key, int64_t min, int64_t max) const {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 3) {
    fail(node, context, fmt::format("'{}' must be an array of 3 integers", key));
  }
  return {integer((*a)[0], context, key, min, max), integer((*a)[1], context, key, min, max),
          integer((*a)[2], context, key, min, max)};
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          double& out) const {
  const toml::node* n = table.get(key);
  if (n != nullptr) out = number(*n, context, key);
  return n != nullptr;
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          float& out) const {
  double v = out;
  const bool present = optional(table, context, key, v);
  out = static_cast<float>(v);
  return present;
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          bool& out) const {
  const toml::node* n = table.get(key);
  if (n != nullptr) out = boolean(*n, context, key);
  return n != nullptr;
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          std::string& out, std::string_view expected) const {
  const toml::node* n = table.get(key);
  if (n != nullptr) out = string(*n, context, key, expected);
  return n != nullptr;
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          int64_t& out, int64_t min, int64_t max) const {
  const toml::node* n = table.get(key);
  if (n != nullptr) out = integer(*n, context, key, min, max);
  return n != nullptr;
}

bool TomlFields::optional(const toml::table& table, std::string_view context, std::string_view key,
                          int& out, int min, int max) const {
  int64_t v = out;
  const bool present = optional(table, context, key, v, min, max);
  out = static_cast<int>(v);
  return present;
}

}  // namespace svx
