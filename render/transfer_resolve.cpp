#include "render/transfer_resolve.h"

#include <fmt/format.h>

#include <cerrno>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/settings_file.h"

namespace svx::render {

TransferFunction load_transfer_function(const std::filesystem::path& path) {
  if (path.extension() == ".toml") {
    const RenderSettings s = load_settings_file(path);
    if (!s.transfer.inline_tf)
      throw InputError(svx::describe(path.string(), "holds no inline [transfer_function] table"));
    return *s.transfer.inline_tf;
  }
  std::ifstream in(path);
  if (!in) throw InputError(describe_errno(path.string(), "cannot open transfer function", errno));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(svx::describe(path.string(), std::string("not JSON: ") + e.what()));
  }
  if (j.is_object() && j.contains("transfer_function")) j = j["transfer_function"];
  return TransferFunction::from_json(j, path.string().c_str());
}

void check_transfer_kind(const TransferFunction& tf, ValueKind kind, const std::string& where,
                         const std::filesystem::path& database) {
  if (tf.kind == kind) return;
  throw InputError(fmt::format("{}: a transfer function for {} data, but {} holds {} data", where,
                               value_kind_name(tf.kind), database.string(), value_kind_name(kind)));
}

TransferFunction resolve_transfer_function(const TransferSource& source,
                                           const DatabaseHeader& header,
                                           const nlohmann::json& metadata,
                                           const std::filesystem::path& database) {
  TransferFunction tf;
  std::string where;
  if (!source.file.empty()) {
    tf = load_transfer_function(source.file);
    where = source.file.string();
  } else if (source.inline_tf) {
    tf = *source.inline_tf;
    where = source.inline_file.string() + ": [transfer_function]";
  } else if (metadata.contains("transfer_function")) {
    where = database.string() + ": metadata transfer_function";
    tf = TransferFunction::from_json(metadata["transfer_function"], where.c_str());
  } else {
    throw InputError(database.string() +
                     ": no transfer function in the scene file, the flags (--tf) or the "
                     "database metadata");
  }
  check_transfer_kind(tf, header.value_kind, where, database);
  return tf;
}

}  // namespace svx::render
