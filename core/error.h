#pragma once
// One error type per domain. Every message names the file (or key), the position and what was
// expected, so a user can act on it without a debugger.

#include <stdexcept>
#include <string>

namespace svx {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A volume, scene or configuration file that does not say what it should.
class InputError : public Error {
 public:
  using Error::Error;
};

// A database record that is corrupt, truncated or of an unknown format version.
class FormatError : public Error {
 public:
  using Error::Error;
};

// The operating system refused an operation (open, read, write, rename, disk full).
class IoError : public Error {
 public:
  using Error::Error;
};

// What the program needs is not on this machine: a CUDA device, a display or an OpenGL context
// (render::DeviceError, viewer::DisplayError). Exit code 3 (core/exit_codes.h).
class UnavailableError : public Error {
 public:
  using Error::Error;
};

// An MPI call failed or ranks disagree.
class MpiError : public Error {
 public:
  using Error::Error;
};

// Builds "path: what" and "path: at byte N: what" messages uniformly.
std::string describe(const std::string& path, const std::string& what);
std::string describe_at(const std::string& path, unsigned long long byte_offset,
                        const std::string& what);
// Appends strerror(errno) to a message about path.
std::string describe_errno(const std::string& path, const std::string& what, int error_number);

}  // namespace svx
