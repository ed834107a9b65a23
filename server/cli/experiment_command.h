#pragma once
/// @file
/// `affmap experiment`: the seed paper's protocol, headless — replications of
/// push, press and lift (lift filtered by the best push model), in parallel.

#include <CLI/App.hpp>

namespace affmap::server::cli {

void add_experiment_command(CLI::App& app);

}  // namespace affmap::server::cli
