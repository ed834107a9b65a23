#pragma once
/// @file
/// One WebSocket client of /ws: its subscriptions, the control messages
/// queued to it in order (bounded), its maps latest-value within its ack
/// window, and the close of a client that reads nothing.
/// Part of the network side (server/net only).

#include "server/net/net_parts.h"

namespace affmap::server::net {

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, HttpServer::Impl& server)
      : ws_(std::move(socket)), server_(server), session_id_(random_hex(4)), close_timer_(ws_.get_executor()) {}

  void accept(Request req);

  // Called from any thread: hops onto the session's strand.
  template <typename F>
  void post(F&& f) {
    asio::post(ws_.get_executor(), [self = shared_from_this(), f = std::forward<F>(f)]() mutable { f(*self); });
  }

  void on_state(std::int64_t run, const std::shared_ptr<const std::string>& message, bool to_everyone);

  void on_metrics(std::int64_t run, const json& rows);

  void on_events(std::int64_t run, const json& events);

  void on_maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps);

  void send_json(const json& message);

  void send_text(std::shared_ptr<const std::string> text);

  void shutdown();

 private:
  struct Subscription {
    std::set<std::string> streams;
    std::int64_t max_points = api::kDefaultMaxPoints;
    std::int64_t last_metrics = 0;
    std::int64_t last_event = 0;
    /// The scene (id, max_points) this client was sent last for the run.
    std::pair<std::uint64_t, std::int64_t> scene_sent{0, -1};
  };
  /// The slot of a run's scene frame in maps_ (the value streams' slots are
  /// their stream codes, 1–4).
  static constexpr int kSceneSlot = 0;

  /// Forgets maps waiting for streams of `run` no longer subscribed.
  void drop_unsubscribed_maps(std::int64_t run);

  bool subscribed(std::int64_t run, const std::string& stream) const;

  void on_accept(beast::error_code ec);

  void do_read();

  void on_read(beast::error_code ec, std::size_t);

  void handle(const std::string& text);

  void subscribe(const api::Subscribe& s);

  void write_next();

  void on_write(beast::error_code ec, std::size_t);

  void close_slow();

  // A peer that reads nothing never lets the close frame out: the socket
  // is closed after a grace period.
  void arm_close_timer();

  websocket::stream<beast::tcp_stream> ws_;
  HttpServer::Impl& server_;
  std::string session_id_;
  asio::steady_timer close_timer_;
  beast::flat_buffer read_buffer_;
  std::map<std::int64_t, Subscription> subs_;
  std::deque<std::shared_ptr<const std::string>> control_;
  std::size_t control_bytes_ = 0;
  /// The maps waiting, latest-value per (run, slot): a scene frame (slot 0)
  /// and a value frame per stream.
  std::map<std::pair<std::int64_t, int>, std::shared_ptr<const std::string>> maps_;
  std::pair<std::int64_t, int> last_map_{0, 0};
  std::shared_ptr<const std::string> in_flight_;
  bool writing_ = false, closing_ = false;
  /// Flow control of maps (Subscribe::map_window; 0: none).
  std::int64_t map_window_ = 0, maps_unacked_ = 0;
};

}  // namespace affmap::server::net
