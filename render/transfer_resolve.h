#pragma once
// The one transfer-function resolver of svx-render, svx-view, svx-accuracy and the Python
// module: which transfer function a session starts with (render/render_settings.h
// TransferSource), and the check that it is for the kind of data the database holds.

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/voxel_type.h"
#include "db/database_header.h"
#include "render/render_settings.h"
#include "render/transfer_function.h"

namespace svx::render {

// A transfer-function file: .toml, a settings file's inline [transfer_function] table; anything
// else JSON, the function itself or an object holding `transfer_function`. InputError naming
// the file.
TransferFunction load_transfer_function(const std::filesystem::path& path);

// source.file when given, else source.inline_tf, else the database metadata's
// `transfer_function`; InputError when there is none, or when it is for the other kind of data
// than `header` says the database holds (check_transfer_kind).
TransferFunction resolve_transfer_function(const TransferSource& source,
                                           const DatabaseHeader& header,
                                           const nlohmann::json& metadata,
                                           const std::filesystem::path& database);

// InputError unless `tf` is for data of `kind`: "WHERE: a transfer function for label data, but
// DATABASE holds intensity data" (where: the file or table the function came from).
void check_transfer_kind(const TransferFunction& tf, ValueKind kind, const std::string& where,
                         const std::filesystem::path& database);

}  // namespace svx::render
