#pragma once
// Running the programs as a user does, for the tests that drive them through a shell: the
// command's exit code and everything it printed (stdout and stderr together).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace svx::testing {

struct CommandResult {
  int exit_code = -1;  // -1: the command could not run or did not exit normally
  std::string output;  // stdout and stderr together
};

inline CommandResult run(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), int(buffer.size()), pipe) != nullptr) r.output += buffer.data();
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace svx::testing
