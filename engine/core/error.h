#pragma once
/// @file
/// The two kinds of failure in affmap.
///
/// - Bad input from a user, a file, a client or a robot: throw
///   `affmap::Error` (or a subclass) with a message someone can act on. The
///   server turns it into an HTTP 4xx / WebSocket error; the CLI prints it.
/// - A broken internal invariant (a bug): `AFFMAP_CHECK(cond)` aborts with
///   file:line, because continuing would corrupt results silently.

#include <stdexcept>
#include <string>

namespace affmap {

/// Bad input: the message names what is wrong and, where it helps, the value.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace internal {
/// Prints "file:line: internal check failed: expr (message)" and aborts.
[[noreturn]] void check_failed(const char* file, int line, const char* expression,
                               const std::string& message);
}  // namespace internal

}  // namespace affmap

/// Aborts on a broken internal invariant. Never use it for user input.
#define AFFMAP_CHECK(condition)                                                   \
  do {                                                                           \
    if (!(condition)) ::affmap::internal::check_failed(__FILE__, __LINE__, #condition, ""); \
  } while (false)

/// As AFFMAP_CHECK, with a message (a std::string expression).
#define AFFMAP_CHECK_MSG(condition, message)                                     \
  do {                                                                           \
    if (!(condition))                                                            \
      ::affmap::internal::check_failed(__FILE__, __LINE__, #condition, (message)); \
  } while (false)
