#pragma once
// A thin owner of one Berkeley DB btree handle (no environment) shared by the database writer
// and reader. Berkeley DB's C++ exceptions are switched off (DB_CXX_NO_EXCEPTIONS): every call's
// return code goes through one check that turns it into IoError (the OS refused: ENOSPC, EFBIG,
// EIO, EACCES, …) or FormatError (the file is not a Berkeley DB btree or its pages are
// corrupt), naming the file and carrying Berkeley DB's own diagnostic text.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <system_error>

class Db;

namespace svx::dbformat {

// A value Berkeley DB allocated with malloc (DB_DBT_MALLOC), owned until destruction.
struct BdbBuffer {
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<void, Free> data;
  std::size_t size = 0;

  std::span<const uint8_t> bytes() const { return {static_cast<const uint8_t*>(data.get()), size}; }
};

class BdbFile {
 public:
  enum class Mode {
    kCreate,    // new file (must not exist), 8 KiB pages, large cache
    kReadOnly,  // DB_RDONLY | DB_THREAD: shared by threads here and by other processes
    kUpdate,    // read-write on an existing file (tests that corrupt records use it)
  };
  BdbFile(const std::filesystem::path& path, Mode mode);
  ~BdbFile();  // closes if still open; errors are ignored there (use close() to see them)
  BdbFile(const BdbFile&) = delete;
  BdbFile& operator=(const BdbFile&) = delete;

  const std::string& path() const { return path_; }

  // Replaces an existing value. `value_crc` is a CRC-32 standing for the value in the file id
  // (close()): crc32_of(value), or a checksum the value already carries over all its other bytes
  // (a record's header CRC), so that a bulk writer need not read the bytes once more.
  void put(std::span<const uint8_t> key, std::span<const uint8_t> value);
  void put(std::span<const uint8_t> key, std::span<const uint8_t> value, uint32_t value_crc);
  void remove(std::span<const uint8_t> key);
  std::optional<BdbBuffer> get(std::span<const uint8_t> key) const;

  // Visits records in key order from the first key ≥ start (all records if start is empty)
  // until visit returns false or the records end.
  using Visitor = std::function<bool(std::span<const uint8_t> key, std::span<const uint8_t> value)>;
  void visit_from(std::span<const uint8_t> start, const Visitor& visit) const;

  void sync();
  // Removes a file and what a create of it may have left: Berkeley DB creates under a
  // temporary name, "__db.<name>" beside it, and renames; a create that failed at that rename
  // leaves the temporary behind, and every later create of the name then fails ("File exists",
  // after Berkeley DB's 100 retries; found by tests/fault). Missing files are no error.
  static void remove_file(const std::filesystem::path& path, std::error_code& ec);
  // Closes the handle; afterwards only the destructor may be called. A file this handle
  // created then gets a file id derived from its records instead of Berkeley DB's unique one,
  // so that equal builds give byte-identical files (docs/FORMAT.md §2.1).
  void close();

 private:
  // Throws for rc != 0; `what` says what was being done.
  void check(int rc, const std::string& what) const;

  // After close: zeroes what Berkeley DB left unset in overflow references, writes the file id.
  void make_bytes_reproducible() const;

  std::string path_;
  Db* db_ = nullptr;
  bool creating_ = false;
  uint64_t content_sum_ = 0, content_xor_ = 0;
};

}  // namespace svx::dbformat
