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

bool WorkDirectory::has_unit(const WorkUnit& unit) const { return fs::exists(unit_path(unit)); }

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

std::size_t WorkDirectory::prepare(const nlohmann::json& fingerprint, bool restart) const {
  const fs::path plan = root_ / "plan.json";
  std::error_code ec;
  // The level queues start afresh on every run (a resumed one skips what is committed).
  fs::remove_all(UnitQueue::folder(root_), ec);
  if (ec) throw IoError(describe_errno(root_.string(), "cannot reset the unit queues", ec.value()));
  fs::create_directories(UnitQueue::folder(root_), ec);
  if (ec) throw IoError(describe_errno(root_.string(), "cannot create the unit queues", ec.value()));
  if (fs::exists(plan)) {
    const std::vector<uint8_t> bytes = read_whole_file(plan);
    nlohmann::json existing;
    try {
      existing = nlohmann::json::parse(bytes.begin(), bytes.end());
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(describe(plan.string(), std::string("unreadable: ") + e.what()));
    }
    if (existing != fingerprint && !restart) {
      std::string changed;
      for (const auto& [key, value] : fingerprint.items()) {
        if (!existing.contains(key) || existing[key] != value) {
          changed += fmt::format("\n  {}: was {}, now {}", key,
                                 existing.contains(key) ? existing[key].dump() : "absent", value.dump());
        }
      }
      throw InputError(describe(
          root_.string(),
          "holds the checkpoints of a different build; changed:" + changed +
              "\nrerun the original command to resume it, or add --restart to discard it"));
    }
    if (existing == fingerprint && !restart) {
      std::size_t units = 0;
      if (fs::exists(root_ / "units")) {
        for (const auto& e : fs::recursive_directory_iterator(root_ / "units")) {
          units += e.path().extension() == ".unit" ? 1 : 0;
        }
      }
      return units;
    }
    fs::remove_all(root_ / "units", ec);
    if (ec) throw IoError(describe_errno(root_.string(), "cannot discard old checkpoints", ec.value()));
  }
  fs::create_directories(root_ / "units", ec);
  if (ec) throw IoError(describe_errno(root_.string(), "cannot create the work directory", ec.value()));
  const std::string text = fingerprint.dump(2) + "\n";
  write_file_atomically(plan, std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  return 0;
}

void WorkDirectory::remove() const {
  std::error_code ec;
  fs::remove_all(root_, ec);
}

}  // namespace svx
