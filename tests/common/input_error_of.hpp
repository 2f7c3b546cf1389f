#pragma once
// The message of the InputError a call throws, for the bad-input tests: "" when the call throws
// nothing, so a check for a piece of the message fails then too. Any other exception propagates
// and fails the test by itself (bad input must end in an InputError, not another error).
#include "common/errors.hpp"

#include <string>
#include <utility>

namespace granseg::testing {

template <class F>
std::string input_error_of(F&& call) {
  try {
    std::forward<F>(call)();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace granseg::testing
