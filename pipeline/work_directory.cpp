#include "pipeline/work_directory.h"

#include <fmt/format.h>

#include "core/error.h"
#include "io/durable_file.h"
#include "pipeline/unit_queue.h"

namespace svx {
namespace fs = std::filesystem;

WorkDirectory::WorkDirectory(fs::path root) : root_(std::move(root)) {}

fs::path WorkDirectory::unit_path(const WorkUnit& unit) const {
  return root_ / "units" / fmt::format("d{}", unit.depth) / (to_string(unit) + ".unit");
}

bool WorkDirectory::has_unit(const WorkUnit& unit) const {
  return fs::exists(unit_path(unit));
}

void WorkDirectory::commit_unit(const UnitFile& unit) const {
  const fs::path path = unit_path(unit.unit);
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) throw IoError(describe_errno(path.parent_path().string(), "cannot create", ec.value()));
  write_file_atomically(path, serialize_unit(unit));
}

UnitFile WorkDirectory::load_unit(const WorkUnit& unit) const {
  const fs::path path = unit_path(unit);
  UnitFile u = parse_unit(read_whole_file(path), path.string());
  if (!(u.unit == unit)) {
    throw FormatError(describe(path.string(), "unit file holds " + to_string(u.unit)));
  }
  return u;
}

std::size_t WorkDirectory::prepare(const nlohmann::json& fingerprint, bool restart,
                                   bool discard_other_build,
                                   std::vector<std::string>* notes) const {
  const fs::path plan = root_ / "plan.json";
  std::error_code ec;
  // The level queues start afresh on every run (a resumed one skips what is committed).
  fs::remove_all(UnitQueue::folder(root_), ec);
  if (ec) throw IoError(describe_errno(root_.string(), "cannot reset the unit queues", ec.value()));
  fs::create_directories(UnitQueue::folder(root_), ec);
  if (ec)
    throw IoError(describe_errno(root_.string(), "cannot create the unit queues", ec.value()));
  nlohmann::json stored = fingerprint;
  stored["work_layout"] = kWorkLayoutVersion;
  if (fs::exists(plan)) {
    const std::vector<uint8_t> bytes = read_whole_file(plan);
    nlohmann::json existing;
    try {
      existing = nlohmann::json::parse(bytes.begin(), bytes.end());
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(describe(plan.string(), std::string("unreadable: ") + e.what()));
    }
    // Another layout first: its units are never read, whatever else changed.
    const nlohmann::json* layout = existing.is_object() && existing.contains("work_layout")
                                       ? &existing["work_layout"]
                                       : nullptr;
    const int found = layout == nullptr ? 1 : layout->is_number_integer() ? layout->get<int>() : -1;
    if (found != kWorkLayoutVersion && !restart && !discard_other_build) {
      throw InputError(describe(
          root_.string(),
          fmt::format("work directory of layout version {}, this svx reads version {} only{}: its "
                      "checkpoints are not read; add --restart (or --overwrite) to discard them "
                      "and build afresh, or resume with the svx that started the build",
                      found < 0 ? std::string("?") : std::to_string(found), kWorkLayoutVersion,
                      found >= 0 && found < kWorkLayoutVersion ? " (written by an older svx)"
                      : found > kWorkLayoutVersion             ? " (written by a newer svx)"
                                                               : "")));
    }
    if (found == kWorkLayoutVersion && existing != stored && !restart && !discard_other_build) {
      std::string changed;
      for (const auto& [key, value] : fingerprint.items()) {
        if (!existing.contains(key) || existing[key] != value) {
          changed +=
              fmt::format("{}{}: was {}, now {}", changed.empty() ? "" : "; ", key,
                          existing.contains(key) ? existing[key].dump() : "absent", value.dump());
        }
      }
      throw InputError(describe(
          root_.string(),
          "holds the checkpoints of a different build (changed: " + changed +
              "): rerun the original command to resume it, or add --restart (or --overwrite) to "
              "discard it"));
    }
    if (existing == stored && !restart) return check_units(notes);
    fs::remove_all(root_ / "units", ec);
    if (ec)
      throw IoError(describe_errno(root_.string(), "cannot discard old checkpoints", ec.value()));
  } else if (fs::exists(root_ / "units")) {
    // Units without the plan they belong to: not resumable.
    fs::remove_all(root_ / "units", ec);
    if (ec)
      throw IoError(describe_errno(root_.string(), "cannot discard old checkpoints", ec.value()));
  }
  fs::create_directories(root_ / "units", ec);
  if (ec)
    throw IoError(describe_errno(root_.string(), "cannot create the work directory", ec.value()));
  const std::string text = stored.dump(2) + "\n";
  write_file_atomically(plan,
                        std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  return 0;
}

std::size_t WorkDirectory::check_units(std::vector<std::string>* notes) const {
  std::size_t units = 0;
  if (!fs::exists(root_ / "units")) return 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root_ / "units")) {
    if (e.path().extension() == ".unit") files.push_back(e.path());
  }
  for (const fs::path& path : files) {
    std::string damage;
    try {
      const UnitFile u = parse_unit(read_whole_file(path), path.string());
      if (unit_path(u.unit) != path) damage = describe(path.string(), "holds " + to_string(u.unit));
    } catch (const Error& e) {
      damage = e.what();
    }
    if (damage.empty()) {
      ++units;
      continue;
    }
    std::error_code ec;
    fs::remove(path, ec);
    if (ec)
      throw IoError(describe_errno(path.string(), "cannot remove the damaged unit", ec.value()));
    if (notes) notes->push_back(damage + ": removed, it will be built again");
  }
  return units;
}

bool WorkDirectory::remove_if_finished(const fs::path& output) const {
  std::error_code ec;
  if (!fs::exists(root_, ec) || !fs::is_regular_file(output, ec)) return false;
  const fs::path plan = root_ / "plan.json";
  if (fs::exists(plan, ec)) {
    const auto plan_time = fs::last_write_time(plan, ec);
    if (ec) return false;
    const auto output_time = fs::last_write_time(output, ec);
    if (ec || plan_time > output_time) return false;
  }
  fs::remove_all(root_, ec);
  if (ec)
    throw IoError(
        describe_errno(root_.string(), "cannot remove a finished build's leftovers", ec.value()));
  return true;
}

void WorkDirectory::remove() const {
  std::error_code ec;
  fs::remove_all(root_, ec);
}

}  // namespace svx
