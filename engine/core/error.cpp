#include "engine/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace affmap::internal {

void check_failed(const char* file, int line, const char* expression,
                  const std::string& message) {
  std::fprintf(stderr, "%s:%d: internal check failed: %s%s%s%s\n", file, line, expression,
               message.empty() ? "" : " (", message.c_str(), message.empty() ? "" : ")");
  std::fflush(stderr);
  std::abort();
}

}  // namespace affmap::internal
