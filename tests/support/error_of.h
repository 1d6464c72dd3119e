#pragma once
// The message of the error a call throws, for tests of error texts: error_of(f) is what f's
// InputError says, or "" when f throws nothing; error_of<Error>(f) takes any svx::Error. Any
// other exception escapes and fails the test.

#include <string>
#include <utility>

#include "core/error.h"

namespace svx::testing {

template <typename ErrorT = svx::InputError, typename F>
std::string error_of(F&& f) {
  try {
    std::forward<F>(f)();
  } catch (const ErrorT& e) {
    return e.what();
  }
  return "";
}

}  // namespace svx::testing
