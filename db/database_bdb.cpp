#include "db/database_bdb.h"

#include <db_cxx.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>
#include <vector>

#include "core/durable_file.h"
#include "core/error.h"
#include "db/database_format.h"
#include "db/record_codec.h"

namespace svx::dbformat {

namespace {

// Berkeley DB reports the detail of a failure ("unexpected file type or format", the page
// number of a corrupt page) through the error callback, not the return code. Keep the last
// message of this thread and append it to the exception text; without a callback Berkeley DB
// would print it to stderr.
thread_local std::string last_bdb_message;

void capture_message(const DbEnv*, const char*, const char* message) {
  last_bdb_message = message ? message : "";
}

std::string take_message() {
  std::string message;
  message.swap(last_bdb_message);
  return message;
}

// A Dbt whose returned memory Berkeley DB reallocs (needed on DB_THREAD handles) and that frees
// it at the end.
struct ReallocDbt {
  Dbt dbt;
  ReallocDbt() { dbt.set_flags(DB_DBT_REALLOC); }
  ~ReallocDbt() { std::free(dbt.get_data()); }
  ReallocDbt(const ReallocDbt&) = delete;
  ReallocDbt& operator=(const ReallocDbt&) = delete;

  void assign(std::span<const uint8_t> bytes) {
    void* buffer = std::realloc(dbt.get_data(), bytes.empty() ? 1 : bytes.size());
    if (!buffer) throw std::bad_alloc();
    if (!bytes.empty()) std::memcpy(buffer, bytes.data(), bytes.size());
    dbt.set_data(buffer);
    dbt.set_size(uint32_t(bytes.size()));
  }
  std::span<const uint8_t> bytes() const {
    return {static_cast<const uint8_t*>(dbt.get_data()), dbt.get_size()};
  }
};

// Reproducible files (docs/FORMAT.md §2.1): Berkeley DB builds pages in buffers it mallocs and
// writes unused parts of them as they were, so heap garbage of the writing process would reach
// the file. Its allocations are zeroed instead (every usable byte: realloc's growth too). Both
// stay compatible with free(), which is how svx releases DB_DBT_MALLOC buffers.
void* zeroed_malloc(std::size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p != nullptr) std::memset(p, 0, malloc_usable_size(p));
  return p;
}

void* zeroed_realloc(void* p, std::size_t n) {
  const std::size_t old = p != nullptr ? malloc_usable_size(p) : 0;
  void* q = std::realloc(p, n == 0 ? 1 : n);
  if (q != nullptr) {
    const std::size_t usable = malloc_usable_size(q);
    if (usable > old) std::memset(static_cast<char*>(q) + old, 0, usable - old);
  }
  return q;
}

void use_zeroed_allocations() {
  static std::once_flag once;
  std::call_once(once, [] {
    db_env_set_func_malloc(&zeroed_malloc);
    db_env_set_func_realloc(&zeroed_realloc);
  });
}

// Reproducible files, the stack side: Berkeley DB 5.3 builds an overflow item's reference
// (BOVERFLOW: unused1 u16, type u8, unused2 u8, pgno u32, tlen u32) in a local variable of
// __bam_ovput and copies it into the leaf page with its three unused bytes never set (they are
// set only in builds configured --enable-umrw; valgrind: "Syscall param pwrite64(buf) points to
// uninitialised byte(s) ... created by a stack allocation at __bam_iitem"). Those bytes are
// whatever the stack held there — left by the calls the same put made before (the search, the
// page cache), so zeroing the stack before each put was not enough (it held by luck with
// 64 KiB pages; with 8 KiB pages the root brick's reference kept 0x1a bytes from one run and not
// the other: LabelCli.EqualBuilds…). Copies of such references also stay behind in a page's
// free space when Berkeley DB moves items (a page split). After the file is closed, BdbFile
// walks every page of the btree from the root (internal and leaf pages: a few per thousand
// bricks) and zeroes each page's free space, the three unset bytes of every overflow reference
// and the padding of every item (items take a multiple of 4 bytes; an internal item's last 2
// held stack bytes too). Of the overflow pages that hold the bricks it reads only the last of
// each chain, whose unused tail holds an evicted page's bytes once the file outgrows the cache
// (make_bytes_reproducible).
constexpr std::size_t kPageHeaderBytes =
    26;                                    // lsn, pgno, prev, next, entries, hf_offset, level, type
constexpr off_t kMetaPageSizeOffset = 20;  // DBMETA.pagesize
constexpr off_t kMetaRootOffset = 88;      // BTMETA.root
constexpr uint8_t kPageInternal = 3;       // P_IBTREE
constexpr uint8_t kPageLeaf = 5;           // P_LBTREE
constexpr uint8_t kItemOverflow = 3;       // B_OVERFLOW
constexpr uint8_t kPageOverflow = 7;       // P_OVERFLOW: hf_offset is its bytes of data

// The Berkeley DB meta page (page 0) holds a 20-byte file id at offset 52 (DBMETA.uid, after
// lsn, pgno, magic, version, pagesize, encrypt_alg, type, metaflags, unused, free, last_pgno,
// nparts, key_count, record_count, flags) that Berkeley DB makes unique from the inode and the
// clock. It only identifies open files inside one shared environment, which svx never uses.
constexpr off_t kMetaMagicOffset = 12;
constexpr off_t kMetaUidOffset = 52;
constexpr uint32_t kBtreeMagic = 0x053162;

uint64_t mix64(uint64_t x) {  // splitmix64's finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

Dbt input_dbt(std::span<const uint8_t> bytes) {
  // Berkeley DB only reads input Dbts; its API is not const-correct.
  return Dbt(const_cast<uint8_t*>(bytes.data()), uint32_t(bytes.size()));
}

}  // namespace

BdbFile::BdbFile(const std::filesystem::path& path, Mode mode)
    : path_(path.string()), creating_(mode == Mode::kCreate) {
  // Writers only (readers need no clean pages); process-wide from then on, and harmless to
  // handles opened before: both allocators are free()-compatible.
  if (mode == Mode::kCreate) use_zeroed_allocations();
  try {
    db_ = new Db(nullptr, DB_CXX_NO_EXCEPTIONS);
  } catch (const DbException& e) {
    throw IoError(describe(path_, fmt::format("cannot create a Berkeley DB handle: {}", e.what())));
  }
  db_->set_errcall(&capture_message);
  uint32_t flags = 0;
  int rc = 0;
  switch (mode) {
    case Mode::kCreate:
      flags = DB_CREATE | DB_EXCL;
      rc = db_->set_pagesize(kPageSize);
      if (rc == 0) rc = db_->set_cachesize(0, kWriterCacheBytes, 1);
      break;
    case Mode::kReadOnly:
      flags = DB_RDONLY | DB_THREAD;
      rc = db_->set_cachesize(0, kReaderCacheBytes, 1);
      break;
    case Mode::kUpdate:
      flags = 0;
      break;
  }
  if (rc == 0) rc = db_->open(nullptr, path_.c_str(), nullptr, DB_BTREE, flags, 0644);
  if (rc != 0) {
    const std::string detail = take_message();
    db_->close(0);  // Berkeley DB requires closing a handle whose open failed
    delete db_;
    db_ = nullptr;
    const std::string what =
        fmt::format("cannot open as a Berkeley DB btree: {}{}", db_strerror(rc),
                    detail.empty() ? "" : " (" + detail + ")");
    // EINVAL from open on an existing file: it is not a btree (another format or garbage).
    if (rc == EINVAL && mode != Mode::kCreate) {
      throw FormatError(
          describe(path_, "not an svx database (not a Berkeley DB btree file): " + what));
    }
    throw IoError(describe(path_, what));
  }
}

BdbFile::~BdbFile() {
  if (db_) {
    db_->close(0);
    delete db_;
  }
}

void BdbFile::check(int rc, const std::string& what) const {
  if (rc == 0) return;
  const std::string detail = take_message();
  const std::string message = describe(
      path_,
      fmt::format("{}: {}{}", what, db_strerror(rc), detail.empty() ? "" : " (" + detail + ")"));
  // Page-level damage is a property of the file, not of the operating system.
  if (rc == DB_PAGE_NOTFOUND || rc == DB_VERIFY_BAD) throw FormatError(message);
  throw IoError(message);
}

void BdbFile::put(std::span<const uint8_t> key, std::span<const uint8_t> value) {
  put(key, value, crc32_of(value));
}

void BdbFile::put(std::span<const uint8_t> key, std::span<const uint8_t> value,
                  uint32_t value_crc) {
  Dbt k = input_dbt(key);
  Dbt v = input_dbt(value);
  check(db_->put(nullptr, &k, &v, 0), "cannot write record");
  // Order-independent digests of what was put, for the file id (close()).
  const uint64_t h = mix64((uint64_t(crc32_of(key)) << 32) | value_crc);
  content_sum_ += h;
  content_xor_ ^= mix64(h);
}

void BdbFile::remove_file(const std::filesystem::path& path, std::error_code& ec) {
  std::filesystem::remove(path, ec);
  if (!ec) std::filesystem::remove(path.parent_path() / ("__db." + path.filename().string()), ec);
}

void BdbFile::remove(std::span<const uint8_t> key) {
  Dbt k = input_dbt(key);
  check(db_->del(nullptr, &k, 0), "cannot delete record");
}

std::optional<BdbBuffer> BdbFile::get(std::span<const uint8_t> key) const {
  Dbt k = input_dbt(key);
  Dbt v;
  v.set_flags(DB_DBT_MALLOC);  // each call gets its own buffer: safe on a DB_THREAD handle
  const int rc = db_->get(nullptr, &k, &v, 0);
  if (rc == DB_NOTFOUND) return std::nullopt;
  check(rc, "cannot read record");
  BdbBuffer buffer;
  buffer.data.reset(v.get_data());
  buffer.size = v.get_size();
  return buffer;
}

void BdbFile::visit_from(std::span<const uint8_t> start, const Visitor& visit) const {
  Dbc* cursor = nullptr;
  check(db_->cursor(nullptr, &cursor, 0), "cannot open a cursor");
  // Closes the cursor however the loop ends (the visitor may throw).
  struct CursorCloser {
    Dbc* c;
    ~CursorCloser() { c->close(); }
  } closer{cursor};

  ReallocDbt key;
  ReallocDbt value;
  uint32_t flags = DB_FIRST;
  if (!start.empty()) {
    key.assign(start);
    flags = DB_SET_RANGE;
  }
  for (;;) {
    const int rc = cursor->get(&key.dbt, &value.dbt, flags);
    if (rc == DB_NOTFOUND) return;
    check(rc, "cannot read the next record");
    if (!visit(key.bytes(), value.bytes())) return;
    flags = DB_NEXT;
  }
}

void BdbFile::sync() {
  check(db_->sync(0), "cannot flush the database to disk");
}

void BdbFile::close() {
  if (!db_) return;
  const int rc = db_->close(0);
  delete db_;  // the handle is gone whatever close returned
  db_ = nullptr;
  check(rc, "cannot close the database");
  if (creating_) make_bytes_reproducible();
}

void BdbFile::make_bytes_reproducible() const {
  const int fd = ::open(path_.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0)
    throw IoError(describe_errno(path_, "cannot reopen to make its bytes reproducible", errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  const auto fail = [&](const std::string& what, int err) {
    return err != 0 ? IoError(describe_errno(path_, what, err))
                    : IoError(describe(path_, what + " (not the btree Berkeley DB just wrote)"));
  };
  // The meta page's fields are in the host's byte order (Berkeley DB swaps on open when not).
  uint8_t meta[kMetaRootOffset + 4];
  if (::pread(fd, meta, sizeof meta, 0) != ssize_t(sizeof meta))
    throw fail("cannot read the meta page", errno);
  const auto u16 = [](const uint8_t* p) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  };
  const auto u32 = [](const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
  };
  if (u32(meta + kMetaMagicOffset) != kBtreeMagic) throw fail("unexpected meta page magic", 0);
  const uint32_t page_size = u32(meta + kMetaPageSizeOffset);
  if (page_size < 512 || page_size > 65536) throw fail("unexpected page size", 0);
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw fail("cannot stat", errno);
  const uint64_t pages = uint64_t(st.st_size) / page_size;

  std::vector<uint8_t> page(page_size);
  const auto read_page_into = [&](std::vector<uint8_t>& into, uint32_t pgno) {
    if (pgno == 0 || pgno >= pages) throw fail(fmt::format("page number {} out of range", pgno), 0);
    std::size_t done = 0;
    if (const int err = read_all_at(fd, into, uint64_t(pgno) * page_size, done))
      throw fail("cannot read a page", err);
    if (done != into.size()) throw fail("a page past the end of the file", 0);
  };
  const auto read_page = [&](uint32_t pgno) { read_page_into(page, pgno); };
  // The last page of an overflow chain (first page `first`, `length` bytes of data): past its
  // data, the bytes of whatever page Berkeley DB's cache held in that memory before, once the
  // file outgrew the cache — which page, depends on where the cache's buffers lie in the
  // process's memory. Zeroed. A bulk put allocates a chain's pages one after another, so the
  // last is first + n − 1 (checked against its header); otherwise the chain is followed.
  std::vector<uint8_t> tail_page(page_size);
  const uint32_t capacity = page_size - uint32_t(kPageHeaderBytes);
  const auto zero_overflow_tail = [&](uint32_t first, uint32_t length) {
    const uint32_t n =
        uint32_t(std::max<uint64_t>(1, (uint64_t(length) + capacity - 1) / capacity));
    const uint32_t on_last = uint32_t(length - uint64_t(n - 1) * capacity);
    const auto read_tail_page = [&](uint32_t pgno) { read_page_into(tail_page, pgno); };
    const auto is_last = [&](uint32_t pgno, uint32_t prev) {  // page pgno is in tail_page
      return tail_page[25] == kPageOverflow && u32(&tail_page[8]) == pgno &&
             u32(&tail_page[16]) == 0 && u16(&tail_page[22]) == on_last &&
             (n == 1 || u32(&tail_page[12]) == prev);
    };
    const uint64_t guess = uint64_t(first) + n - 1;
    uint32_t last = guess < pages ? uint32_t(guess) : 0;
    if (last != 0) read_tail_page(last);
    if (last == 0 || !is_last(last, last - 1)) {
      last = first;
      for (uint32_t i = 1;; ++i) {
        read_tail_page(last);
        if (tail_page[25] != kPageOverflow || i > n) throw fail("unexpected overflow chain", 0);
        const uint32_t next = u32(&tail_page[16]);
        if (next == 0) break;
        last = next;
      }
      if (u16(&tail_page[22]) != on_last) throw fail("unexpected overflow chain", 0);
    }
    const auto from = tail_page.begin() + std::ptrdiff_t(kPageHeaderBytes + on_last);
    if (std::any_of(from, tail_page.end(), [](uint8_t v) { return v != 0; })) {
      std::fill(from, tail_page.end(), uint8_t(0));
      if (const int err = write_all_at(fd, tail_page, off_t(last) * page_size))
        throw fail("cannot write a page", err);
    }
  };
  // Every page of the btree, from the root: its free space (between the item index and the
  // lowest item, where Berkeley DB leaves copies of items it moved, stack bytes included) is
  // zeroed, and on leaf pages the unset bytes of every overflow reference.
  std::vector<uint32_t> todo{u32(meta + kMetaRootOffset)};
  for (uint64_t visited = 0; !todo.empty(); ++visited) {
    if (visited > pages) throw fail("a loop in the btree", 0);
    const uint32_t pgno = todo.back();
    todo.pop_back();
    read_page(pgno);
    const uint8_t type = page[25];
    if (type != kPageLeaf && type != kPageInternal) throw fail("unexpected btree page", 0);
    const std::size_t entries = u16(&page[20]), high_free = u16(&page[22]);
    const std::size_t index_end = kPageHeaderBytes + 2 * entries;
    if (index_end > high_free || high_free > page_size) throw fail("unexpected btree page", 0);
    const auto before = page;
    std::fill(page.begin() + std::ptrdiff_t(index_end), page.begin() + std::ptrdiff_t(high_free),
              uint8_t(0));
    for (std::size_t i = 0; i < entries; ++i) {
      const std::size_t item = u16(&page[kPageHeaderBytes + 2 * i]);
      if (item < high_free || item + 8 > page_size) throw fail("unexpected btree item", 0);
      uint8_t* b = &page[item];
      // An item's bytes are padded to a multiple of 4, the padding never set.
      std::size_t used = 0;
      if (type ==
          kPageInternal) {  // BINTERNAL: len u16, type u8, unused u8, pgno u32, nrecs u32, key
        todo.push_back(u32(b + 4));
        used = 12 + std::size_t(u16(b));
      } else if ((b[2] & 0x7f) == kItemOverflow) {  // BOVERFLOW (12 bytes)
        b[0] = b[1] = b[3] = 0;
        used = 12;
        zero_overflow_tail(u32(b + 4), u32(b + 8));
      } else {  // B_KEYDATA: len u16, type u8, bytes
        used = 3 + std::size_t(u16(b));
      }
      const std::size_t padded = (used + 3) & ~std::size_t(3);
      if (item + padded > page_size) throw fail("unexpected btree item", 0);
      std::fill(b + used, b + padded, uint8_t(0));
    }
    if (page != before) {
      if (const int err = write_all_at(fd, page, off_t(pgno) * page_size))
        throw fail("cannot write a page", err);
    }
  }
  // "SVXD", then the two 64-bit digests of the records put: equal files for equal builds, and
  // files of different content keep different ids.
  uint8_t id[20] = {'S', 'V', 'X', 'D'};
  put_le64(id + 4, content_sum_);
  put_le64(id + 12, content_xor_);
  if (const int err = write_all_at(fd, id, kMetaUidOffset))
    throw fail("cannot write the file id", err);
}

}  // namespace svx::dbformat
