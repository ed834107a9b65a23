#include "server/net/http_server.h"

#include "server/net/http_session.h"
#include "server/net/net_parts.h"
#include "server/net/ws_session.h"

namespace affmap::server::net {

void HttpServer::Impl::do_accept() {
  acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (stopping) return;
    if (!ec) {
      std::make_shared<HttpSession>(std::move(socket), *this)->run();
    } else if (ec != asio::error::operation_aborted) {
      spdlog::warn("accept: {}", ec.message());
    }
    do_accept();
  });
}

// ---- the server -----------------------------------------------------------------------

HttpServer::HttpServer(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  if (impl_->options.token.empty()) throw Error("the server needs a token");
  if (impl_->options.threads < 1 || impl_->options.threads > 64) {
    throw Error("threads must be in [1, 64], got " + std::to_string(impl_->options.threads));
  }
}

HttpServer::~HttpServer() {
  stop();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
}

void HttpServer::listen(live::RunManager& manager, api::Api& api) {
  impl_->manager = &manager;
  impl_->api = &api;
  beast::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind, ec);
  if (ec) throw Error("--bind: \"" + impl_->options.bind + "\" is not an IP address");
  const tcp::endpoint endpoint(address, impl_->options.port);
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw Error("cannot listen on " + impl_->options.bind + ":" + std::to_string(impl_->options.port) + ": " +
                ec.message());
  }
  impl_->do_accept();
}

std::uint16_t HttpServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void HttpServer::run(bool handle_signals) {
  std::unique_ptr<asio::signal_set> signals;
  if (handle_signals) {
    signals = std::make_unique<asio::signal_set>(impl_->ioc, SIGINT, SIGTERM);
    signals->async_wait([this](beast::error_code ec, int signal) {
      if (ec) return;
      spdlog::info("signal {}: stopping (live runs end their current iteration)", signal);
      stop();
    });
  }
  for (int i = 1; i < impl_->options.threads; ++i) impl_->threads.emplace_back([this] { impl_->ioc.run(); });
  impl_->ioc.run();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
  impl_->threads.clear();
}

void HttpServer::stop() {
  if (impl_->stopping.exchange(true)) return;
  asio::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->acceptor.close(ec);
    for (auto& s : impl_->live_sessions()) s->post([](WsSession& session) { session.shutdown(); });
    // Let the close frames leave, then end the loop.
    auto timer = std::make_shared<asio::steady_timer>(impl_->ioc, std::chrono::milliseconds(300));
    timer->async_wait([this, timer](beast::error_code) { impl_->ioc.stop(); });
  });
}

void HttpServer::state(std::int64_t run, const json& summary, bool to_everyone) {
  auto message = std::make_shared<const std::string>(
      json{{"op", "state"}, {"run", run}, {"state", summary}}.dump(-1, ' ', false, json::error_handler_t::replace));
  for (auto& s : impl_->live_sessions()) {
    s->post([run, message, to_everyone](WsSession& session) { session.on_state(run, message, to_everyone); });
  }
}

void HttpServer::metrics(std::int64_t run, const json& rows) {
  for (auto& s : impl_->live_sessions()) s->post([run, rows](WsSession& session) { session.on_metrics(run, rows); });
}

void HttpServer::events(std::int64_t run, const json& events) {
  for (auto& s : impl_->live_sessions()) {
    s->post([run, events](WsSession& session) { session.on_events(run, events); });
  }
}

void HttpServer::maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps) {
  for (auto& s : impl_->live_sessions()) s->post([run, maps](WsSession& session) { session.on_maps(run, maps); });
}

void HttpServer::broadcast(const json& message) {
  auto text = std::make_shared<const std::string>(message.dump(-1, ' ', false, json::error_handler_t::replace));
  for (auto& s : impl_->live_sessions()) s->post([text](WsSession& session) { session.send_text(text); });
}

}  // namespace affmap::server::net
