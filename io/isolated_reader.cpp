#include "io/isolated_reader.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.h"
#include "io/dense_volume_reader.h"

extern char** environ;

namespace svx {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr int kWorkerSocket = 3;  // the worker's end of the socket pair
constexpr int kWorkerMemory = 4;  // the memfd the boxes cross in

// ---- the messages: options and volume info as JSON ------------------------------------------

json to_json(const Index3& i) {
  return json::array({i.x, i.y, i.z});
}
Index3 index_from(const json& j) {
  return {j.at(0).get<int64_t>(), j.at(1).get<int64_t>(), j.at(2).get<int64_t>()};
}

json options_to_json(const VolumeOpenOptions& o) {
  json j{{"byte_order", byte_order_name(o.byte_order)},
         {"header_bytes", o.header_bytes},
         {"hdf5_dataset", o.hdf5_dataset}};
  if (o.dims) j["dims"] = to_json(*o.dims);
  if (o.type) j["type"] = voxel_type_name(*o.type);
  if (o.spacing) j["spacing"] = *o.spacing;
  return j;
}
VolumeOpenOptions options_from_json(const json& j) {
  VolumeOpenOptions o;
  o.byte_order = parse_byte_order(j.at("byte_order").get<std::string>(), "byte_order");
  o.header_bytes = j.at("header_bytes").get<uint64_t>();
  o.hdf5_dataset = j.at("hdf5_dataset").get<std::string>();
  if (j.contains("dims")) o.dims = index_from(j["dims"]);
  if (j.contains("type")) o.type = parse_voxel_type(j["type"].get<std::string>(), "type");
  if (j.contains("spacing")) o.spacing = j["spacing"].get<std::array<double, 3>>();
  return o;
}

json info_to_json(const VolumeInfo& i) {
  return {{"path", i.path},
          {"format", i.format},
          {"dims", to_json(i.dims)},
          {"type", voxel_type_name(i.type)},
          {"byte_order", byte_order_name(i.byte_order)},
          {"spacing", i.spacing},
          {"compressed", i.compressed},
          {"data_files", i.data_files},
          {"nifti_intent", i.nifti_intent},
          {"details", i.details},
          {"warnings", i.warnings}};
}
VolumeInfo info_from_json(const json& j) {
  VolumeInfo i;
  i.path = j.at("path").get<std::string>();
  i.format = j.at("format").get<std::string>();
  i.dims = index_from(j.at("dims"));
  i.type = parse_voxel_type(j.at("type").get<std::string>(), "type");
  i.byte_order = parse_byte_order(j.at("byte_order").get<std::string>(), "byte_order");
  i.spacing = j.at("spacing").get<std::array<double, 3>>();
  i.compressed = j.at("compressed").get<bool>();
  i.data_files = j.at("data_files").get<std::vector<std::string>>();
  i.nifti_intent = j.at("nifti_intent").get<int>();
  i.details = j.at("details").get<std::vector<std::pair<std::string, std::string>>>();
  i.warnings = j.at("warnings").get<std::vector<std::string>>();
  return i;
}

// An exception as a reply, and back: the same type and message on both sides. Anything not an
// svx::Error stays "internal" (a plain runtime_error), so it is not mistaken for bad input.
json error_reply(const std::exception& e) {
  const char* kind = "internal";
  if (dynamic_cast<const InputError*>(&e)) {
    kind = "input";
  } else if (dynamic_cast<const FormatError*>(&e)) {
    kind = "format";
  } else if (dynamic_cast<const IoError*>(&e)) {
    kind = "io";
  } else if (dynamic_cast<const UnavailableError*>(&e)) {
    kind = "unavailable";
  } else if (dynamic_cast<const Error*>(&e)) {
    kind = "error";
  }
  return {{"ok", false}, {"kind", kind}, {"message", e.what()}};
}
[[noreturn]] void rethrow(const json& reply) {
  const std::string kind = reply.value("kind", "internal");
  const std::string message = reply.value("message", "svx-read-worker: error without a message");
  if (kind == "input") throw InputError(message);
  if (kind == "format") throw FormatError(message);
  if (kind == "io") throw IoError(message);
  if (kind == "unavailable") throw UnavailableError(message);
  if (kind == "error") throw Error(message);
  throw std::runtime_error(message);
}

// ---- the socket: lines of JSON ----------------------------------------------

// false when the peer has gone (EOF, reset) before everything was sent.
bool send_all(int fd, const void* data, std::size_t size) {
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::send(fd, p, size, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= std::size_t(n);
  }
  return true;
}
bool send_line(int fd, const json& j) {
  const std::string s = j.dump() + "\n";
  return send_all(fd, s.data(), s.size());
}
// Lines from a socket, read in blocks (a request or reply is one short line).
class LineReader {
 public:
  explicit LineReader(int fd) : fd_(fd) {}
  // The next line without its newline; false on EOF (or an error) before a newline.
  bool next(std::string& line) {
    for (;;) {
      if (const std::size_t nl = pending_.find('\n'); nl != std::string::npos) {
        line.assign(pending_, 0, nl);
        pending_.erase(0, nl + 1);
        return true;
      }
      char block[4096];
      const ssize_t n = ::recv(fd_, block, sizeof block, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      pending_.append(block, std::size_t(n));
    }
  }

 private:
  int fd_;
  std::string pending_;
};

// ---- where the worker is ----------------------------------------------------------------------

bool executable(const std::string& path) {
  return !path.empty() && ::access(path.c_str(), X_OK) == 0;
}

// The worker binary, or "" to read in this process.
std::string worker_path() {
  if (const char* env = std::getenv("SVX_READ_WORKER")) {
    const std::string p = env;
    if (p == "none") return "";
    if (!executable(p)) {
      throw UnavailableError(
          fmt::format("SVX_READ_WORKER={}: no executable there (unset it to use svx-read-worker "
                      "beside svx, or set it to 'none' to read in this process)",
                      p));
    }
    return p;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string beside = (self.parent_path() / "svx-read-worker").string();
    if (executable(beside)) return beside;
  }
#ifdef SVX_READ_WORKER_BUILT
  if (executable(SVX_READ_WORKER_BUILT)) return SVX_READ_WORKER_BUILT;
#endif
  return "";
}

// The box bytes: one memfd mapped by both processes. The parent grows it before a larger
// request; each side maps it at the size of the largest box so far.
class SharedBox {
 public:
  explicit SharedBox(int fd) : fd_(fd) {}
  ~SharedBox() {
    if (data_ != nullptr) ::munmap(data_, size_);
    if (fd_ >= 0) ::close(fd_);
  }
  SharedBox(const SharedBox&) = delete;
  SharedBox& operator=(const SharedBox&) = delete;
  // Maps at least `bytes` (growing the file first when `grow`); errno-style result, 0 on success.
  int reserve(std::size_t bytes, bool grow) {
    if (bytes <= size_) return 0;
    if (grow && ::ftruncate(fd_, off_t(bytes)) != 0) return errno;
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
    if (p == MAP_FAILED) return errno;
    if (data_ != nullptr) ::munmap(data_, size_);
    data_ = static_cast<std::byte*>(p);
    size_ = bytes;
    return 0;
  }
  std::byte* data() const { return data_; }

 private:
  int fd_ = -1;
  std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

// The parent's end: the socket and the worker's pid, closed and reaped when destroyed — also
// when the reader's constructor throws (an open that failed in the worker).
struct WorkerChannel {
  int socket = -1;
  pid_t pid = 0;
  WorkerChannel() = default;
  WorkerChannel(const WorkerChannel&) = delete;
  WorkerChannel& operator=(const WorkerChannel&) = delete;
  ~WorkerChannel() {
    if (socket >= 0) ::close(socket);  // the worker reads EOF and exits
    if (pid > 0) {
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
};

// ---- the parent's side -------------------------------------------------------------------------

class IsolatedReader final : public VolumeReader {
 public:
  IsolatedReader(const std::string& worker, const std::string& spec,
                 const VolumeOpenOptions& options, std::string library)
      : spec_(spec), library_(std::move(library)) {
    spawn(worker, spec, options);
    json reply;
    if (!receive_reply("opening it", reply)) fail("opening it");
    if (!reply.value("ok", false)) rethrow(reply);
    info_ = info_from_json(reply.at("info"));
  }
  IsolatedReader(const IsolatedReader&) = delete;
  IsolatedReader& operator=(const IsolatedReader&) = delete;

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    std::lock_guard lock(mutex_);
    const std::string what = "reading the box " + box_text(box);
    json reply;
    if (!dead_.empty()) throw InputError(dead_);
    if (const int err = box_->reserve(dst.size(), true)) {
      throw IoError(describe_errno(
          spec_, "cannot map " + std::to_string(dst.size()) + " bytes shared with svx-read-worker",
          err));
    }
    if (!send_line(channel_.socket, {{"op", "read"},
                                     {"lo", to_json(box.lo)},
                                     {"hi", to_json(box.hi)},
                                     {"bytes", dst.size()}}) ||
        !receive_reply(what, reply)) {
      fail(what);
    }
    if (!reply.value("ok", false)) rethrow(reply);
    if (!dst.empty()) std::memcpy(dst.data(), box_->data(), dst.size());
  }

  void verify() const override {
    std::lock_guard lock(mutex_);
    json reply;
    if (!dead_.empty()) throw InputError(dead_);
    if (!send_line(channel_.socket, {{"op", "verify"}}) || !receive_reply("verifying it", reply))
      fail("verifying it");
    if (!reply.value("ok", false)) rethrow(reply);
  }

  // The worker's own counters; the last ones it gave once it has gone (its reads still count).
  ProcessIo worker_io() const override {
    std::lock_guard lock(mutex_);
    json reply;
    if (!dead_.empty()) return last_io_;
    if (!send_line(channel_.socket, {{"op", "io"}})) {
      note_death("counting its reads");
    } else if (receive_reply("counting its reads", reply) && reply.value("ok", false)) {
      last_io_.rchar = reply.value("rchar", last_io_.rchar);
      last_io_.read_bytes = reply.value("read_bytes", last_io_.read_bytes);
    }
    return last_io_;
  }

 private:
  void spawn(const std::string& worker, const std::string& spec, const VolumeOpenOptions& options) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      throw IoError(describe_errno(spec, "cannot create the socket to svx-read-worker", errno));
    }
    channel_.socket = sv[0];
    lines_ = std::make_unique<LineReader>(channel_.socket);
    const int memory = ::memfd_create("svx-read-worker", MFD_CLOEXEC);
    if (memory < 0) {
      ::close(sv[1]);
      throw IoError(
          describe_errno(spec, "cannot create the memory shared with svx-read-worker", errno));
    }
    box_ = std::make_unique<SharedBox>(memory);
    // The worker's socket and memory go to its fds 3 and 4 (dup2 clears close-on-exec there).
    // Both are first moved above them, so that no dup2 is onto itself (which would keep the
    // flag) or onto the other's source. Its stdout goes to our stderr, so a library printing
    // there cannot corrupt the protocol.
    const int child_socket = ::fcntl(sv[1], F_DUPFD_CLOEXEC, 10);
    ::close(sv[1]);
    const int child_memory = ::fcntl(memory, F_DUPFD_CLOEXEC, 10);
    if (child_socket < 0 || child_memory < 0) {
      const int err = errno;
      if (child_socket >= 0) ::close(child_socket);
      if (child_memory >= 0) ::close(child_memory);
      throw IoError(describe_errno(spec, "cannot pass descriptors to svx-read-worker", err));
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, child_socket, kWorkerSocket);
    posix_spawn_file_actions_adddup2(&actions, child_memory, kWorkerMemory);
    posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
    const std::string options_text = options_to_json(options).dump();
    std::vector<char*> argv{const_cast<char*>(worker.c_str()), const_cast<char*>(spec.c_str()),
                            const_cast<char*>(options_text.c_str()), nullptr};
    pid_t pid = 0;
    const int rc = ::posix_spawn(&pid, worker.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(child_socket);
    ::close(child_memory);
    if (rc != 0) throw IoError(describe_errno(spec, "cannot start " + worker, rc));
    channel_.pid = pid;
  }

  bool receive_reply(const std::string& what, json& reply) const {
    std::string line;
    if (!lines_->next(line)) {
      note_death(what);
      return false;
    }
    try {
      reply = json::parse(line);
    } catch (const json::exception&) {
      dead_ = describe(spec_, "svx-read-worker sent a reply svx cannot parse while " + what);
      return false;
    }
    return true;
  }

  // The worker has gone: how it ended, as the message of this and every later call.
  void note_death(const std::string& what) const {
    int status = 0;
    pid_t got = 0;
    while ((got = ::waitpid(channel_.pid, &status, 0)) < 0 && errno == EINTR) {
    }
    channel_.pid = 0;
    std::string how = "ended";
    if (got > 0 && WIFSIGNALED(status)) {
      const int sig = WTERMSIG(status);
      how = fmt::format("ended svx-read-worker with signal {} ({})", sig, ::strsignal(sig));
    } else if (got > 0 && WIFEXITED(status)) {
      how = fmt::format("ended svx-read-worker with exit status {}", WEXITSTATUS(status));
    }
    dead_ = describe(spec_, fmt::format("{} {} while {}: the file is damaged, or {} is faulty (svx "
                                        "runs {} in a process of its own, so this ends the read, "
                                        "not svx)",
                                        library_, how, what, library_, library_));
  }

  // The worker is gone (a request could not be sent, or no reply came): the error of this and
  // every later call. A send fails only once the worker has closed its end (it has ended, or is
  // ending), so note_death's wait returns.
  [[noreturn]] void fail(const std::string& what) const {
    if (dead_.empty()) note_death(what);
    throw InputError(dead_);
  }

  std::string spec_, library_;
  mutable WorkerChannel channel_;
  std::unique_ptr<LineReader> lines_;
  std::unique_ptr<SharedBox> box_;
  mutable std::mutex mutex_;
  mutable std::string dead_;   // why the worker is gone, once it is
  mutable ProcessIo last_io_;  // the worker's counters when it last gave them
};

// The fallback: the reader of this process, its volume's warnings saying so.
class InProcessReader final : public VolumeReader {
 public:
  InProcessReader(std::unique_ptr<VolumeReader> inner, std::string warning)
      : inner_(std::move(inner)) {
    info_ = inner_->info();
    info_.warnings.push_back(std::move(warning));
  }
  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    inner_->read_box(box, dst);
  }
  void verify() const override { inner_->verify(); }
  ProcessIo worker_io() const override { return inner_->worker_io(); }

 private:
  std::unique_ptr<VolumeReader> inner_;
};

// ---- the worker's side
// ---------------------------------------------------------------------------

int serve(const VolumeReader& reader) {
  std::string line;
  SharedBox box(kWorkerMemory);
  LineReader lines(kWorkerSocket);
  while (lines.next(line)) {
    json reply{{"ok", true}};
    try {
      const json request = json::parse(line);
      const std::string op = request.at("op").get<std::string>();
      if (op == "read") {
        const Box3 b{index_from(request.at("lo")), index_from(request.at("hi"))};
        const auto bytes = request.at("bytes").get<std::size_t>();
        if (const int err = box.reserve(bytes, false)) {
          throw IoError(describe_errno("svx-read-worker", "cannot map the shared box", err));
        }
        reader.read_box(b, std::span<std::byte>(box.data(), bytes));
      } else if (op == "verify") {
        reader.verify();
      } else if (op == "io") {
        const ProcessIo io = self_process_io();
        reply["rchar"] = io.rchar;
        reply["read_bytes"] = io.read_bytes;
      } else {
        throw std::runtime_error("svx-read-worker: unknown request '" + op + "'");
      }
    } catch (const std::exception& e) {
      reply = error_reply(e);
    }
    if (!send_line(kWorkerSocket, reply)) return 0;
  }
  return 0;  // the parent closed the socket
}

}  // namespace

std::unique_ptr<VolumeReader> open_isolated_volume(const std::string& spec,
                                                   const VolumeOpenOptions& options,
                                                   const std::string& library) {
  const std::string worker = worker_path();
  if (worker.empty()) {
    return std::make_unique<InProcessReader>(
        open_volume_in_process(spec, options),
        fmt::format("{} runs in this process (no svx-read-worker beside the program or in the "
                    "build, or SVX_READ_WORKER=none): a damaged file can end it",
                    library));
  }
  return std::make_unique<IsolatedReader>(worker, spec, options, library);
}

int run_read_worker(int argc, char** argv) {
  if (argc != 3 || ::fcntl(kWorkerSocket, F_GETFD) < 0 || ::fcntl(kWorkerMemory, F_GETFD) < 0) {
    std::fprintf(stderr,
                 "svx-read-worker: started by svx to read one DICOM series or HDF5 dataset in a "
                 "process of its own (io/isolated_reader.h); not a command to run by hand\n");
    return 2;
  }
  std::unique_ptr<VolumeReader> reader;
  json reply;
  try {
    reader = open_volume_in_process(argv[1], options_from_json(json::parse(argv[2])));
    reply = {{"ok", true}, {"info", info_to_json(reader->info())}};
  } catch (const std::exception& e) {
    reply = error_reply(e);
  }
  if (!send_line(kWorkerSocket, reply) || !reader) return 0;
  return serve(*reader);
}

}  // namespace svx
