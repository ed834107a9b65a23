#pragma once
/// @file
/// `affmap serve`'s network side (Boost.Beast): one port for the API
/// (server/api), the WebSocket /ws and the dashboard's files, served by a
/// fixed pool of I/O threads. It is the run manager's Hub: what runs publish
/// reaches the subscribed sessions through it, control messages in order
/// and never dropped (up to a per-session bound), maps latest-value.

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/live/hub.h"

namespace affmap::server::live {
class RunManager;
}
namespace affmap::server::api {
class Api;
}

namespace affmap::server::net {

struct ServerOptions {
  std::string bind = "127.0.0.1";
  /// 0: any free port (port() tells which).
  std::uint16_t port = 8080;
  std::string token;
  std::string web_root;
  int threads = 2;
  std::size_t max_body_bytes = 1 << 20;
  std::size_t max_message_bytes = 64 * 1024;
  std::size_t control_backlog_bytes = 8 << 20;
  /// WebSocket: a ping after half of it without data, closed after all of it.
  double idle_timeout_s = 20;
  std::string version;
};

class HttpServer final : public live::Hub {
 public:
  explicit HttpServer(ServerOptions options);
  ~HttpServer() override;

  /// Binds and listens; afterwards port() is known.
  /// @throw affmap::Error naming the address when it cannot bind
  void listen(live::RunManager& manager, api::Api& api);
  std::uint16_t port() const;
  /// Runs the I/O threads until stop() (or SIGINT/SIGTERM when
  /// handle_signals). Returns when they are done.
  void run(bool handle_signals);
  /// Stops accepting, closes the sessions, ends run(). Thread-safe.
  void stop();

  // live::Hub
  void state(std::int64_t run, const nlohmann::json& summary, bool to_everyone) override;
  void metrics(std::int64_t run, const nlohmann::json& rows) override;
  void events(std::int64_t run, const nlohmann::json& events) override;
  void maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps) override;
  void broadcast(const nlohmann::json& message) override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace affmap::server::net
