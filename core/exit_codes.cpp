#include "core/exit_codes.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <string>

#include "core/error.h"

namespace svx::exit_code {
namespace {

int report(std::string_view program, const char* kind, const char* what, int code) {
  std::fprintf(stderr, "%s: %s: %s\n", std::string(program).c_str(), kind, what);
  return code;
}

}  // namespace

int run_guarded(std::string_view program, const std::function<int()>& body) {
  try {
    return body();
  } catch (const UnavailableError& e) {
    return report(program, "error", e.what(), kCannotRun);
  } catch (const Error& e) {
    return report(program, "error", e.what(), kError);
  } catch (const std::filesystem::filesystem_error& e) {
    return report(program, "error", e.what(), kError);
  } catch (const std::bad_alloc&) {
    return report(program, "error", "out of memory (std::bad_alloc)", kError);
  } catch (const std::exception& e) {
    return report(program, "internal error", e.what(), kInternal);
  }
}

}  // namespace svx::exit_code
