#pragma once
// One exit-code table for every program (svx, svx-build, svx-render, svx-view, svx-accuracy and
// the bench tools); README.md ("Exit codes") and docs/RELIABILITY.md carry the same table.
//
//   0        success (svx diff: the databases hold the same content)
//   1        an error the user can act on: bad input or flags, I/O, a corrupt or refused
//            database, a refused build (svx-build), bricks drawn from a stand-in because their
//            record is broken (svx-render), databases that differ (svx diff), problems found
//            (svx info --verify)
//   2        svx-build ranks other than 0 on a command-line error (rank 0 prints it, with
//            CLI11's code)
//   3        the program cannot run on this machine: no CUDA device for --backend cuda, no
//            display or headless OpenGL context (svx-render, svx-view)
//   4        internal error: an exception that is not one of svx's errors (a bug: please
//            report it with the message)
//   100–127  command-line errors, CLI11's codes (unknown flag, missing argument, bad value)

#include <functional>
#include <string_view>

namespace svx::exit_code {

inline constexpr int kOk = 0;
inline constexpr int kError = 1;
inline constexpr int kUsageOtherRank = 2;
inline constexpr int kCannotRun = 3;
inline constexpr int kInternal = 4;

// Runs a program's body and returns its exit code; an exception that escapes it is printed as
// "PROGRAM: error: WHAT" and mapped onto the table: svx::UnavailableError → kCannotRun, other
// svx::Error, std::filesystem::filesystem_error and std::bad_alloc → kError, any other
// std::exception (caught last) → kInternal, "PROGRAM: internal error: WHAT".
int run_guarded(std::string_view program, const std::function<int()>& body);

}  // namespace svx::exit_code
