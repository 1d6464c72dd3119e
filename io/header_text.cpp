#include "io/header_text.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cstdlib>
#include <filesystem>

#include "core/error.h"

namespace svx::header_text {

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && space(s.front())) s.remove_prefix(1);
  while (!s.empty() && space(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const std::size_t start = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

int64_t parse_int(std::string_view word, const std::string& path, std::string_view field) {
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || end != word.data() + word.size()) {
    throw InputError(
        describe(path, fmt::format("field '{}': '{}' is not an integer", field, word)));
  }
  return v;
}

double parse_double(std::string_view word, const std::string& path, std::string_view field) {
  // strtod (not from_chars) accepts "nan", "inf" and a leading '+', as header writers emit.
  const std::string copy(word);
  char* end = nullptr;
  const double v = std::strtod(copy.c_str(), &end);
  if (copy.empty() || end != copy.c_str() + copy.size()) {
    throw InputError(describe(path, fmt::format("field '{}': '{}' is not a number", field, word)));
  }
  return v;
}

std::vector<int64_t> parse_ints(std::string_view value, std::size_t count, const std::string& path,
                                std::string_view field) {
  const auto w = words(value);
  if (w.size() != count) {
    throw InputError(describe(path, fmt::format("field '{}': expected {} integers, found '{}'",
                                                field, count, trim(value))));
  }
  std::vector<int64_t> out;
  for (auto x : w) out.push_back(parse_int(x, path, field));
  return out;
}

std::vector<double> parse_doubles(std::string_view value, std::size_t count,
                                  const std::string& path, std::string_view field) {
  const auto w = words(value);
  if (w.size() != count) {
    throw InputError(describe(path, fmt::format("field '{}': expected {} numbers, found '{}'",
                                                field, count, trim(value))));
  }
  std::vector<double> out;
  for (auto x : w) out.push_back(parse_double(x, path, field));
  return out;
}

std::string relative_to_header(const std::string& header_path, std::string_view name) {
  const std::filesystem::path file(name);
  if (file.is_absolute()) return file.string();
  return (std::filesystem::path(header_path).parent_path() / file).string();
}

std::optional<std::string> HeaderFields::find(std::string_view name) const {
  const auto it = fields_.find(lower(name));
  if (it == fields_.end()) return std::nullopt;
  return it->second;
}

std::string HeaderFields::required(std::string_view name) const {
  auto v = find(name);
  if (!v) throw InputError(describe(path_, fmt::format("missing required field '{}'", name)));
  return *v;
}

}  // namespace svx::header_text
