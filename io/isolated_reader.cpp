#include "io/isolated_reader.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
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

extern char** environ;

namespace svx {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr int kWorkerSocket = 3;  // the worker's end of the socket pair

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

// ---- the socket: lines of JSON, then raw bytes ----------------------------------------------

// false when the peer has gone (EOF, reset) before everything was sent or received.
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
bool recv_all(int fd, void* data, std::size_t size) {
  char* p = static_cast<char*>(data);
  while (size > 0) {
    const ssize_t n = ::recv(fd, p, size, 0);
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
// One line (without its newline); false on EOF before a newline. Byte by byte: a reply line is
// short and is followed by raw bytes that must stay unread.
bool recv_line(int fd, std::string& line) {
  line.clear();
  for (char c;;) {
    if (!recv_all(fd, &c, 1)) return false;
    if (c == '\n') return true;
    line.push_back(c);
  }
}

std::string box_text(const Box3& b) {
  return fmt::format("[{}, {}) x [{}, {}) x [{}, {})", b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z,
                     b.hi.z);
}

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

// ---- the parent's side -------------------------------------------------------------------------

class IsolatedReader final : public VolumeReader {
 public:
  IsolatedReader(const std::string& worker, const std::string& spec,
                 const VolumeOpenOptions& options, std::string library)
      : spec_(spec), library_(std::move(library)) {
    spawn(worker, spec, options);
    json reply;
    if (!receive_reply("opening it", reply)) fail();
    if (!reply.value("ok", false)) rethrow(reply);
    info_ = info_from_json(reply.at("info"));
  }
  ~IsolatedReader() override {
    if (socket_ >= 0) ::close(socket_);  // the worker reads EOF and exits
    if (pid_ > 0) {
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  IsolatedReader(const IsolatedReader&) = delete;
  IsolatedReader& operator=(const IsolatedReader&) = delete;

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    std::lock_guard lock(mutex_);
    const std::string what = "reading the box " + box_text(box);
    json reply;
    if (!dead_.empty()) throw InputError(dead_);
    if (!send_line(socket_, {{"op", "read"},
                             {"lo", to_json(box.lo)},
                             {"hi", to_json(box.hi)},
                             {"bytes", dst.size()}}) ||
        !receive_reply(what, reply)) {
      fail();
    }
    if (!reply.value("ok", false)) rethrow(reply);
    if (!recv_all(socket_, dst.data(), dst.size())) {
      note_death(what);
      fail();
    }
  }

  void verify() const override {
    std::lock_guard lock(mutex_);
    json reply;
    if (!dead_.empty()) throw InputError(dead_);
    if (!send_line(socket_, {{"op", "verify"}}) || !receive_reply("verifying it", reply)) fail();
    if (!reply.value("ok", false)) rethrow(reply);
  }

 private:
  void spawn(const std::string& worker, const std::string& spec, const VolumeOpenOptions& options) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      throw IoError(describe_errno(spec, "cannot create the socket to svx-read-worker", errno));
    }
    socket_ = sv[0];
    // The worker's end goes to its fd 3 (dup2 clears close-on-exec there; an end that already
    // is fd 3 is moved first, since dup2 onto itself would leave the flag set). Its stdout goes
    // to our stderr, so a library printing there cannot corrupt the protocol.
    int child = sv[1];
    if (child == kWorkerSocket) {
      child = ::fcntl(sv[1], F_DUPFD_CLOEXEC, kWorkerSocket + 1);
      ::close(sv[1]);
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, child, kWorkerSocket);
    posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
    const std::string options_text = options_to_json(options).dump();
    std::vector<char*> argv{const_cast<char*>(worker.c_str()), const_cast<char*>(spec.c_str()),
                            const_cast<char*>(options_text.c_str()), nullptr};
    const int rc = ::posix_spawn(&pid_, worker.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(child);
    if (rc != 0) {
      pid_ = 0;
      throw IoError(describe_errno(spec, "cannot start " + worker, rc));
    }
  }

  bool receive_reply(const std::string& what, json& reply) const {
    std::string line;
    if (!recv_line(socket_, line)) {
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
    while ((got = ::waitpid(pid_, &status, 0)) < 0 && errno == EINTR) {
    }
    pid_ = 0;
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

  [[noreturn]] void fail() const { throw InputError(dead_); }

  std::string spec_, library_;
  int socket_ = -1;
  mutable pid_t pid_ = 0;
  mutable std::mutex mutex_;
  mutable std::string dead_;  // why the worker is gone, once it is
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

 private:
  std::unique_ptr<VolumeReader> inner_;
};

// ---- the worker's side
// ---------------------------------------------------------------------------

int serve(const VolumeReader& reader) {
  std::string line;
  std::vector<std::byte> buffer;
  while (recv_line(kWorkerSocket, line)) {
    json reply{{"ok", true}};
    bool with_bytes = false;
    try {
      const json request = json::parse(line);
      const std::string op = request.at("op").get<std::string>();
      if (op == "read") {
        const Box3 box{index_from(request.at("lo")), index_from(request.at("hi"))};
        buffer.resize(request.at("bytes").get<std::size_t>());
        reader.read_box(box, buffer);
        with_bytes = true;
      } else if (op == "verify") {
        reader.verify();
      } else {
        throw std::runtime_error("svx-read-worker: unknown request '" + op + "'");
      }
    } catch (const std::exception& e) {
      reply = error_reply(e);
    }
    if (!send_line(kWorkerSocket, reply)) return 0;
    if (with_bytes && !send_all(kWorkerSocket, buffer.data(), buffer.size())) return 0;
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
  if (argc != 3 || ::fcntl(kWorkerSocket, F_GETFD) < 0) {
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
