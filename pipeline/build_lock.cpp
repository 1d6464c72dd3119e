#include "pipeline/build_lock.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <ctime>
#include <sstream>

#include "core/durable_file.h"
#include "core/error.h"

namespace svx {
namespace {

std::string host_name() {
  std::array<char, 256> name{};
  if (::gethostname(name.data(), name.size() - 1) != 0) return "unknown-host";
  return name.data();
}

std::string read_holder(int fd) {
  std::array<char, 512> buf{};
  const ssize_t n = ::pread(fd, buf.data(), buf.size() - 1, 0);
  std::string text = n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

struct Holder {
  std::string host;
  long pid = 0;
  long long since = 0;
};

bool parse_holder(const std::string& text, Holder& h) {
  std::istringstream in(text);
  return static_cast<bool>(in >> h.host >> h.pid >> h.since) && h.pid > 0;
}

std::string describe_holder(const std::string& text) {
  Holder h;
  if (!parse_holder(text, h)) return text.empty() ? "holder unknown" : "holder '" + text + "'";
  const std::time_t t = static_cast<std::time_t>(h.since);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::array<char, 32> when{};
  std::strftime(when.data(), when.size(), "%Y-%m-%d %H:%M:%S UTC", &tm);
  return fmt::format("pid {} on host {}, since {}", h.pid, h.host, when.data());
}

// Without flock: is the recorded holder certainly gone?
bool holder_is_dead(const std::string& text) {
  Holder h;
  if (!parse_holder(text, h) || h.host != host_name()) return false;
  return ::kill(static_cast<pid_t>(h.pid), 0) != 0 && errno == ESRCH;
}

bool same_file(int fd, const std::filesystem::path& path) {
  struct stat a {
  }, b{};
  return ::fstat(fd, &a) == 0 && ::stat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
         a.st_ino == b.st_ino;
}

}  // namespace

std::string lock_holder_text() {
  return fmt::format("{} {} {}", host_name(), static_cast<long>(::getpid()),
                     static_cast<long long>(std::time(nullptr)));
}

BuildLock::BuildLock(std::filesystem::path lock_path) : path_(std::move(lock_path)) {
  const std::string name = path_.string();
  for (int attempt = 0; attempt < 100; ++attempt) {
    fd_ = ::open(name.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) throw IoError(describe_errno(name, "cannot create the build lock", errno));
    const std::string previous = read_holder(fd_);
    if (::flock(fd_, LOCK_EX | LOCK_NB) == 0) {
      flocked_ = true;
    } else if (errno == EWOULDBLOCK) {
      ::close(fd_);
      fd_ = -1;
      throw IoError(describe(
          name, fmt::format("another build is writing this output ({}); wait for it to finish, "
                            "or stop it first",
                            describe_holder(previous))));
    } else if (!previous.empty() && !holder_is_dead(previous)) {
      // No flock here (ENOLCK, EOPNOTSUPP): the recorded holder decides.
      ::close(fd_);
      fd_ = -1;
      throw IoError(describe(
          name, fmt::format("another build is writing this output ({}); if it is certainly "
                            "gone, remove this file",
                            describe_holder(previous))));
    }
    // The holder before us may have removed the file between our open and our flock: then we
    // hold a lock on an unlinked file, and must try again on the new one.
    if (!same_file(fd_, path_)) {
      ::close(fd_);
      fd_ = -1;
      continue;
    }
    stale_ = previous;
    const std::string text = lock_holder_text() + "\n";
    int err = ::ftruncate(fd_, 0) == 0 ? 0 : errno;
    if (err == 0)
      err = write_all_at(fd_, {reinterpret_cast<const uint8_t*>(text.data()), text.size()}, 0);
    if (err != 0) {
      ::close(fd_);
      fd_ = -1;
      throw IoError(describe_errno(name, "cannot write the build lock", err));
    }
    return;
  }
  throw IoError(describe(name, "cannot take the build lock: the file keeps being replaced"));
}

BuildLock::~BuildLock() {
  if (fd_ < 0) return;
  // Unlink while still holding it: a build waiting on this file then retries on a new one.
  if (same_file(fd_, path_)) ::unlink(path_.c_str());
  if (flocked_) ::flock(fd_, LOCK_UN);
  ::close(fd_);
}

}  // namespace svx
