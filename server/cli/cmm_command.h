#pragma once
/// @file
/// `affmap cmm train|predict`: the classifier on CSV feature streams.

#include <CLI/App.hpp>

namespace affmap::server::cli {

/// Adds the `cmm` subcommand and its own subcommands to the application.
/// The callbacks throw affmap::Error on bad input; main() reports it.
void add_cmm_command(CLI::App& app);

}  // namespace affmap::server::cli
