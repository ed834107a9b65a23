#pragma once
/// @file
/// `affmap sim snapshot|act`: look at and poke the built-in simulator.

#include <CLI/App.hpp>

namespace affmap::server::cli {

void add_sim_command(CLI::App& app);

}  // namespace affmap::server::cli
