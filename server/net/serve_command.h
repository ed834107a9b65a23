#pragma once
/// @file
/// `affmap serve`: the exploration server (docs/api.md) on the simulator by
/// default, with the dashboard, until SIGINT/SIGTERM.

#include <CLI/App.hpp>

namespace affmap::server::net {

void add_serve_command(CLI::App& app);

}  // namespace affmap::server::net
