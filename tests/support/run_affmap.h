#pragma once
// Runs the real `affmap` binary (AFFMAP_BINARY, set by the test's CMake) with
// its output captured in files of a temporary folder.

#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "tests/support/temp_dir.h"

namespace affmap::testing {

struct CommandResult {
  int code;  ///< exit status, -1 when killed by a signal
  std::string out, err;
};

/// @param args the command line after the binary, shell-quoted by the caller
inline CommandResult run_affmap(const TempDir& dir, const std::string& args) {
  const std::string out = dir.file("stdout"), err = dir.file("stderr");
  const int status =
      std::system((std::string(AFFMAP_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_text(out), read_text(err)};
}

}  // namespace affmap::testing
