#pragma once
// Small helpers shared by the text-header formats (NRRD, MetaImage): trimming, case-folding,
// splitting values into words and parsing numbers with errors that name the file and field.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace svx::header_text {

std::string_view trim(std::string_view s);
std::string lower(std::string_view s);
// Whitespace-separated words.
std::vector<std::string_view> words(std::string_view s);

// Parse a whole word (no trailing characters) or throw InputError "path: field 'name': ...".
int64_t parse_int(std::string_view word, const std::string& path, std::string_view field);
double parse_double(std::string_view word, const std::string& path, std::string_view field);
// Exactly `count` numbers.
std::vector<int64_t> parse_ints(std::string_view value, std::size_t count, const std::string& path,
                                std::string_view field);
std::vector<double> parse_doubles(std::string_view value, std::size_t count,
                                  const std::string& path, std::string_view field);

// The fields of a text header, keyed by lower-cased name, with lookups whose errors name the
// file: what both NRRD and MetaImage readers ask of their headers.
class HeaderFields {
 public:
  HeaderFields(const std::map<std::string, std::string>& fields, const std::string& path)
      : fields_(fields), path_(path) {}
  std::optional<std::string> find(std::string_view name) const;
  // InputError "path: missing required field 'Name'" when absent.
  std::string required(std::string_view name) const;

 private:
  const std::map<std::string, std::string>& fields_;
  const std::string& path_;
};

// The directory of header_path joined with a data file name (absolute names stay as they are).
std::string relative_to_header(const std::string& header_path, std::string_view name);

}  // namespace svx::header_text
