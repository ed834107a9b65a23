#pragma once
// The message of the affmap::Error a call throws, for tests that check the
// exact text users read.

#include <string>

#include "engine/core/error.h"

namespace affmap::testing {

/// @return the error's message, or "(no error)" when the call returns
template <typename F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace affmap::testing
