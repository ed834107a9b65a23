#include "server/net/serve_command.h"

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "server/api/api.h"
#include "server/live/run_manager.h"
#include "server/net/http_server.h"
#include "server/run/robot_factory.h"
#include "server/version.h"

namespace affmap::server::net {
namespace {

struct ServeArgs {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string db = "affmap.db";
  std::string token;
  std::string robot = "sim";
  std::string web = std::string(AFFMAP_SOURCE_DIR) + "/web";
  std::string presets = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";
  std::vector<std::string> data;
  int threads = 2;
  double label_timeout = 0;
  double idle_timeout = 20;
  double owner_check = 5;
  double live_map_hz = 30;
  std::string live_map_supervoxels = "organised";
};

/// A CLI11 validator from a check that throws: the empty string when it
/// passes, else what it threw.
template <typename Check>
std::function<std::string(const std::string&)> reporting(Check check) {
  return [check](const std::string& text) {
    try {
      check(text);
      return std::string();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
  };
}

std::string generated_token() {
  std::random_device device;
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (int i = 0; i < 32; ++i) out += digits[device() & 15u];
  return out;
}

void serve(const ServeArgs& args) {
  std::string token = args.token;
  if (token.empty()) {
    if (const char* env = std::getenv("AFFMAP_TOKEN")) token = env;
  }
  if (token.empty()) token = generated_token();
  for (char c : token) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') {
      throw Error("--token: use letters, digits, '-', '_' or '.' only (it travels in headers and cookies)");
    }
  }
  if (token.size() < 8) throw Error("--token: at least 8 characters");
  live::ManagerOptions manager_options;
  manager_options.db_path = args.db;
  manager_options.presets_dir = args.presets;
  manager_options.robot = parse_robot_choice(args.robot);
  for (const std::string& dir : args.data) manager_options.data_roots.emplace_back(dir);
  manager_options.label_timeout_s = args.label_timeout;
  manager_options.owner_check_s = args.owner_check;
  manager_options.live_map.max_hz = args.live_map_hz;
  manager_options.live_map.supervoxels = live::live_supervoxels_from_string(args.live_map_supervoxels);
  manager_options.code_version = std::string(kVersion) + " (" + kRevision + ")";

  net::ServerOptions options;
  options.bind = args.bind;
  options.port = static_cast<std::uint16_t>(args.port);
  options.token = token;
  options.web_root = args.web;
  options.threads = args.threads;
  options.idle_timeout_s = args.idle_timeout;
  options.version = kVersion;

  net::HttpServer server(options);
  {
    live::RunManager manager(manager_options, server);
    api::Api api(manager, kVersion, kRevision);
    server.listen(manager, api);
    std::string roots;
    for (const auto& root : manager.options().data_roots) roots += (roots.empty() ? "" : ", ") + root.string();
    spdlog::info("clients' configs may name files under {}", roots);
    const std::string host = args.bind == "0.0.0.0" ? "127.0.0.1" : args.bind;
    std::printf("affmap: serving http://%s:%u/?token=%s  (database %s, robot %s)\n", host.c_str(),
                static_cast<unsigned>(server.port()), token.c_str(), args.db.c_str(), args.robot.c_str());
    std::fflush(stdout);
    server.run(true);
    spdlog::info("waiting for live runs to end their current iteration");
    manager.shutdown();
  }
  spdlog::info("stopped");
}

}  // namespace

void add_serve_command(CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  CLI::App* cmd = app.add_subcommand("serve", "Serve the exploration API, WebSocket and dashboard");
  cmd->add_option("--bind", args->bind, "address to listen on (127.0.0.1: this machine only)")->capture_default_str();
  cmd->add_option("--port", args->port, "TCP port (0: any free one)")->capture_default_str()->check(CLI::Range(0, 65535));
  cmd->add_option("--db", args->db, "the store (SQLite file, created if missing)")->capture_default_str();
  cmd->add_option("--token", args->token,
                  "access token (else $AFFMAP_TOKEN, else a generated one, printed)");
  cmd->add_option("--robot", args->robot, "sim, replay[:DIR] (recorded clouds), ros[:CONFIG] (the PR2 over ROS1) or bag:FILE")->capture_default_str();
  cmd->add_option("--web", args->web, "the dashboard's folder")->capture_default_str();
  cmd->add_option("--presets", args->presets, "folder of experiment presets")->capture_default_str();
  cmd->add_option("--data", args->data,
                  "a folder whose files (scenes, recorded clouds) clients' run configs may name; repeatable "
                  "(default: the project's configs/ and the store's folder)");
  cmd->add_option("--threads", args->threads, "I/O threads")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--label-timeout", args->label_timeout,
                  "seconds a run waits for an operator's label before pausing (0: forever)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--owner-check", args->owner_check,
                  "seconds between checks that the servers driving other running runs of the store are "
                  "alive (0: only when runs are listed or resumed)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--live-map-hz", args->live_map_hz,
                  "the live relevance map between actions, for robots that stream their camera (ros): views "
                  "scored per second at most (0: off)")
      ->capture_default_str()
      ->check(reporting([](const std::string& text) {
        live::LiveMapOptions o;
        o.max_hz = std::stod(text);
        o.validate();
      }));
  cmd->add_option("--live-map-supervoxels", args->live_map_supervoxels,
                  "the live map's supervoxels: organised (PCL's VCCS bit for bit, fast, at the run's resolutions, "
                  "whatever method the run's config names) or run (exactly the run's perception)")
      ->capture_default_str()
      ->check(reporting([](const std::string& text) { live::live_supervoxels_from_string(text); }));
  cmd->add_option("--idle-timeout", args->idle_timeout,
                  "seconds of WebSocket silence before a client is dropped (pinged at half)")
      ->capture_default_str()
      ->check(CLI::Range(2.0, 3600.0));
  cmd->callback([args] { serve(*args); });
}

}  // namespace affmap::server::net
