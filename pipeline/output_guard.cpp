#include "pipeline/output_guard.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace svx {
namespace fs = std::filesystem;

std::vector<fs::path> build_output_paths(const fs::path& output) {
  std::vector<fs::path> paths{output};
  for (const char* suffix : {".partial", ".lock", ".work"}) {
    fs::path p = output;
    p += suffix;
    paths.push_back(std::move(p));
  }
  return paths;
}

void check_output_path(const fs::path& output, const std::vector<std::string>& input_files) {
  std::error_code ec;
  if (fs::is_directory(output, ec)) {
    throw InputError(describe(output.string(),
                              "output is a directory, expected a database file "
                              "name (such as out.svxdb)"));
  }
  const std::vector<fs::path> written = build_output_paths(output);
  const fs::path work = written.back();
  const fs::path work_canonical = fs::weakly_canonical(work, ec);
  for (const std::string& input : input_files) {
    for (const fs::path& path : written) {
      std::error_code eq;
      if (fs::equivalent(path, input, eq) && !eq) {
        throw InputError(describe(
            output.string(),
            fmt::format("the build would write {}, which is the input file {}: choose another "
                        "output",
                        path.string(), input)));
      }
    }
    std::error_code ic;
    const fs::path in = fs::weakly_canonical(input, ic);
    if (ic || work_canonical.empty()) continue;
    auto [w, i] = std::mismatch(work_canonical.begin(), work_canonical.end(), in.begin(), in.end());
    if (w == work_canonical.end()) {
      throw InputError(describe(output.string(),
                                fmt::format("the input file {} lies inside the work directory {}, "
                                            "which the build replaces: choose another output",
                                            input, work.string())));
    }
  }
}

}  // namespace svx
