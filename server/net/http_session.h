#pragma once
/// @file
/// One HTTP connection: reads requests, answers the API and the
/// dashboard's files, and hands a WebSocket upgrade to a WsSession.
/// Part of the network side (server/net only).

#include "server/net/net_parts.h"

namespace affmap::server::net {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, HttpServer::Impl& server) : stream_(std::move(socket)), server_(server) {}

  void run() { asio::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::do_read, shared_from_this())); }

 private:
  void do_read();

  void on_read(beast::error_code ec, std::size_t);

  void upgrade(Request req);

  void handle(Request req);

  void handle_api(Request req, const std::string& raw_path, const std::string& query);

  void send(Response res, bool close_after);

  void close();

  beast::tcp_stream stream_;
  HttpServer::Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
};

}  // namespace affmap::server::net
