#pragma once
/// @file
/// `affmap run`: one replication of an experiment, headless.

#include <CLI/App.hpp>

namespace affmap::server::cli {

void add_run_command(CLI::App& app);

}  // namespace affmap::server::cli
