/* Fault injection for the writer paths (LD_PRELOAD): makes one kind of system call fail, or
 * write short, on files whose path contains SVX_FAULT_PATH, after SVX_FAULT_AFTER such calls
 * succeeded. Every later matching call fails too (a full disk stays full), except for "short",
 * which halves every write: correct code loops and succeeds.
 *
 *   SVX_FAULT_OP     write | fsync | rename | short
 *   SVX_FAULT_ERRNO  ENOSPC | EIO (default EIO)
 *   SVX_FAULT_AFTER  matching calls let through first (default 0)
 *   SVX_FAULT_PATH   substring of the file's path (/proc/self/fd/N for write and fsync)
 *
 * Covers write, pwrite, pwrite64, fsync, fdatasync and rename: svx's own durable files and
 * Berkeley DB's page writes both go through them. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <unistd.h>

static atomic_long calls;

static int op_is(const char* op) {
  const char* v = getenv("SVX_FAULT_OP");
  return v != NULL && strcmp(v, op) == 0;
}

static int fault_errno(void) {
  const char* v = getenv("SVX_FAULT_ERRNO");
  return v != NULL && strcmp(v, "ENOSPC") == 0 ? ENOSPC : EIO;
}

static int path_matches(const char* path) {
  const char* want = getenv("SVX_FAULT_PATH");
  return want != NULL && path != NULL && strstr(path, want) != NULL;
}

static int fd_matches(int fd) {
  char link[64], target[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, target, sizeof target - 1);
  if (n <= 0) return 0;
  target[n] = '\0';
  return path_matches(target);
}

/* Whether this matching call is past the calls let through. */
static int due(void) {
  const char* v = getenv("SVX_FAULT_AFTER");
  const long after = v ? atol(v) : 0;
  return atomic_fetch_add(&calls, 1) >= after;
}

#define NEXT(name) ((__typeof__(&name))dlsym(RTLD_NEXT, #name))

static size_t shortened(size_t n) {
  return n > 1 ? n / 2 : n;
}

ssize_t write(int fd, const void* buf, size_t n) {
  if ((op_is("write") || op_is("short")) && fd > 2 && fd_matches(fd) && due()) {
    if (op_is("short")) return NEXT(write)(fd, buf, shortened(n));
    errno = fault_errno();
    return -1;
  }
  return NEXT(write)(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t off) {
  if ((op_is("write") || op_is("short")) && fd_matches(fd) && due()) {
    if (op_is("short")) return NEXT(pwrite)(fd, buf, shortened(n), off);
    errno = fault_errno();
    return -1;
  }
  return NEXT(pwrite)(fd, buf, n, off);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off_t off) {
  if ((op_is("write") || op_is("short")) && fd_matches(fd) && due()) {
    if (op_is("short")) return NEXT(pwrite64)(fd, buf, shortened(n), off);
    errno = fault_errno();
    return -1;
  }
  return NEXT(pwrite64)(fd, buf, n, off);
}

int fsync(int fd) {
  if (op_is("fsync") && fd_matches(fd) && due()) {
    errno = fault_errno();
    return -1;
  }
  return NEXT(fsync)(fd);
}

int fdatasync(int fd) {
  if (op_is("fsync") && fd_matches(fd) && due()) {
    errno = fault_errno();
    return -1;
  }
  return NEXT(fdatasync)(fd);
}

int rename(const char* from, const char* to) {
  if (op_is("rename") && (path_matches(from) || path_matches(to)) && due()) {
    errno = fault_errno();
    return -1;
  }
  return NEXT(rename)(from, to);
}
