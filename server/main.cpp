// affmap: the command-line entry point.

#include <malloc.h>

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/cli/bag_command.h"
#include "server/cli/cmm_command.h"
#include "server/cli/runs_command.h"
#include "server/cli/run_command.h"
#include "server/net/serve_command.h"
#include "server/cli/sim_command.h"
#include "server/cli/experiment_command.h"
#include "server/cli/perception_commands.h"
#include "server/version.h"

int main(int argc, char** argv) {
  // Keep freed memory in the process: glibc would otherwise hand it back to
  // the kernel after each training step, and every store commit would pay
  // the page faults again (measured: 2.0 → 0.2 ms CPU per commit).
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // Setting it fixes glibc's threshold for serving a block by its own mmap
  // at 128 kB, so every cloud, image and PCL buffer (megabytes) would be
  // mapped and unmapped again, its pages faulted in at each use: keep blocks
  // up to 32 MB in the heap. Measured (push, 30 sim iterations): describe
  // 133 → 96 ms, observe 60 → 23 ms; peak memory 226 → 347 MB. Results
  // unchanged (the allocator decides addresses, not values).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  // Logs go to stderr so that stdout carries only results (CSV, JSON).
  spdlog::set_default_logger(spdlog::stderr_color_mt("affmap"));
  spdlog::set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");

  CLI::App app{"affmap: affordances maps by interactive perception"};
  app.set_version_flag("--version",
                       std::string("affmap ") + affmap::server::kVersion + " (" +
                           affmap::server::kRevision + ")");
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.parse_complete_callback([&] { spdlog::set_level(spdlog::level::from_str(log_level)); });
  app.require_subcommand(1);
  affmap::server::cli::add_cmm_command(app);
  affmap::server::cli::add_runs_command(app);
  affmap::server::cli::add_run_command(app);
  affmap::server::cli::add_runs_resume_command(app);
  affmap::server::cli::add_experiment_command(app);
  affmap::server::cli::add_perception_commands(app);
  affmap::server::cli::add_sim_command(app);
  affmap::server::net::add_serve_command(app);
  affmap::server::cli::add_bag_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const affmap::Error& e) {
    std::fprintf(stderr, "affmap: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "affmap: unexpected error: %s\n", e.what());
    return 3;
  }
  return 0;
}
