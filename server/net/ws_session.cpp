#include "server/net/ws_session.h"

namespace affmap::server::net {

void WsSession::accept(Request req) {
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = std::chrono::seconds(30);
  timeout.idle_timeout = std::chrono::milliseconds(static_cast<long>(server_.options.idle_timeout_s * 1000));
  timeout.keep_alive_pings = true;
  ws_.set_option(timeout);
  const bool protocol = offers_protocol(req);
  ws_.set_option(websocket::stream_base::decorator([protocol](websocket::response_type& res) {
    res.set(http::field::server, "affmap");
    if (protocol) res.set(http::field::sec_websocket_protocol, std::string(kProtocol));
  }));
  ws_.read_message_max(server_.options.max_message_bytes);
  // A message is one frame, written in one go: Beast's default fragments
  // into 4 kB frames, a thousand system calls for a scene of a megabyte.
  ws_.auto_fragment(false);
  // Without TCP_NODELAY a small map right after a scene waits for the
  // peer's delayed acknowledgement (40 ms on Linux) under Nagle's rule.
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ignored);
  ws_.async_accept(req, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
}

void WsSession::on_state(std::int64_t run, const std::shared_ptr<const std::string>& message, bool to_everyone) {
  if (to_everyone || subscribed(run, "state")) send_text(message);
}

void WsSession::on_metrics(std::int64_t run, const json& rows) {
  auto it = subs_.find(run);
  if (it == subs_.end() || !it->second.streams.count("metrics")) return;
  json fresh = json::array();
  for (const json& row : rows) {
    const std::int64_t i = row.value("iteration", std::int64_t{0});
    if (i > it->second.last_metrics) {
      fresh.push_back(row);
      it->second.last_metrics = i;
    }
  }
  if (!fresh.empty()) send_json({{"op", "metrics"}, {"run", run}, {"rows", fresh}});
}

void WsSession::on_events(std::int64_t run, const json& events) {
  auto it = subs_.find(run);
  if (it == subs_.end() || !it->second.streams.count("events")) return;
  json fresh = json::array();
  for (const json& e : events) {
    const std::int64_t id = e.value("id", std::int64_t{0});
    if (id > it->second.last_event) {
      fresh.push_back(e);
      it->second.last_event = id;
    }
  }
  if (!fresh.empty()) send_json({{"op", "events"}, {"run", run}, {"events", fresh}});
}

void WsSession::on_maps(std::int64_t run, const std::shared_ptr<const live::MapSource>& maps) {
  auto it = subs_.find(run);
  if (it == subs_.end() || closing_) return;
  Subscription& sub = it->second;
  bool any = false;
  for (live::MapStream s : live::kMapStreams) {
    if (!sub.streams.count(std::string(live::to_string(s)))) continue;
    maps_[{run, static_cast<int>(s)}] = maps->frame(s);
    any = true;
  }
  if (!any) return;
  // The values refer to their scene: a client that does not hold it gets it
  // first (write_next sends a run's scene before its values). A scene still
  // waiting that the newest values no longer refer to is dropped.
  const std::pair<std::uint64_t, std::int64_t> scene{maps->scene_id(), sub.max_points};
  if (sub.scene_sent != scene) {
    maps_[{run, kSceneSlot}] = maps->scene_frame(static_cast<std::size_t>(sub.max_points));
  } else {
    maps_.erase({run, kSceneSlot});
  }
  write_next();
}

void WsSession::send_json(const json& message) {
  send_text(std::make_shared<const std::string>(message.dump(-1, ' ', false, json::error_handler_t::replace)));
}

void WsSession::send_text(std::shared_ptr<const std::string> text) {
  if (closing_) return;
  if (control_bytes_ + text->size() > server_.options.control_backlog_bytes) {
    close_slow();
    return;
  }
  control_bytes_ += text->size();
  control_.push_back(std::move(text));
  write_next();
}

void WsSession::shutdown() {
  if (closing_) return;
  closing_ = true;
  control_.clear();
  maps_.clear();
  ws_.async_close(websocket::close_reason(websocket::close_code::going_away, "the server stops"),
                  [self = shared_from_this()](beast::error_code) {});
  arm_close_timer();
}

void WsSession::drop_unsubscribed_maps(std::int64_t run) {
  auto sub = subs_.find(run);
  for (auto m = maps_.begin(); m != maps_.end();) {
    const int slot = m->first.second;
    const bool wanted =
        m->first.first != run ||
        (sub != subs_.end() &&
         (slot == kSceneSlot ? std::any_of(live::kMapStreams.begin(), live::kMapStreams.end(),
                                           [&](live::MapStream s) { return subscribed(run, std::string(live::to_string(s))); })
                             : subscribed(run, std::string(live::to_string(static_cast<live::MapStream>(slot))))));
    m = wanted ? std::next(m) : maps_.erase(m);
  }
}

bool WsSession::subscribed(std::int64_t run, const std::string& stream) const {
  auto it = subs_.find(run);
  return it != subs_.end() && it->second.streams.count(stream);
}

void WsSession::on_accept(beast::error_code ec) {
  if (ec) return;
  server_.add_session(shared_from_this());
  json runs = json::array();
  for (const json& s : server_.manager->summaries()) runs.push_back(s);
  send_json({{"op", "hello"},
             {"version", server_.options.version},
             {"session", session_id_},
             {"runs", runs},
             {"streams", api::kStreams},
             {"map_protocol", live::kMapProtocol},
             {"limits", {{"max_message_bytes", server_.options.max_message_bytes},
                         {"max_points", api::kMaxPoints},
                         {"control_backlog_bytes", server_.options.control_backlog_bytes}}}});
  do_read();
}

void WsSession::do_read() {
  ws_.async_read(read_buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this()));
}

void WsSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      // Beast has already failed the connection with close code 1009.
      spdlog::debug("ws {}: message over {} bytes: closed", session_id_, server_.options.max_message_bytes);
    }
    closing_ = true;
    return;
  }
  if (!ws_.got_text()) {
    read_buffer_.consume(read_buffer_.size());
    closing_ = true;
    control_.clear();
    maps_.clear();
    ws_.async_close(websocket::close_reason(websocket::close_code::unknown_data, "binary messages are not accepted"),
                    [self = shared_from_this()](beast::error_code) {});
    arm_close_timer();
    return;
  }
  const std::string text = beast::buffers_to_string(read_buffer_.data());
  read_buffer_.consume(read_buffer_.size());
  handle(text);
  if (!closing_) do_read();
}

void WsSession::handle(const std::string& text) {
  try {
    const api::ClientMessage message = api::parse_client_message(text);
    if (const auto* ack = std::get_if<api::Ack>(&message)) {
      maps_unacked_ = maps_unacked_ > ack->maps ? maps_unacked_ - ack->maps : 0;
      write_next();
    } else if (const auto* ping = std::get_if<api::Ping>(&message)) {
      send_json({{"op", "pong"}, {"id", ping->id}});
    } else if (const auto* u = std::get_if<api::Unsubscribe>(&message)) {
      auto it = subs_.find(u->run);
      if (it != subs_.end()) {
        if (u->streams) {
          for (const auto& s : *u->streams) it->second.streams.erase(s);
        }
        if (!u->streams || it->second.streams.empty()) subs_.erase(it);
      }
      drop_unsubscribed_maps(u->run);
      send_json({{"op", "unsubscribed"}, {"run", u->run}});
    } else {
      subscribe(std::get<api::Subscribe>(message));
    }
  } catch (const api::ApiError& e) {
    send_json({{"op", "error"}, {"error", e.error()}, {"detail", e.detail()}});
  } catch (const live::CommandError& e) {
    send_json({{"op", "error"}, {"error", e.error()}, {"detail", e.detail()}});
  } catch (const std::exception& e) {
    send_json({{"op", "error"}, {"error", "internal error"}, {"detail", e.what()}});
  }
}

void WsSession::subscribe(const api::Subscribe& s) {
  const json summary = server_.manager->summary(s.run);  // 404 for an unknown run
  Subscription& sub = subs_[s.run];
  sub.streams = s.streams;
  sub.max_points = s.max_points;
  sub.last_metrics = s.metrics_from > 0 ? s.metrics_from - 1 : 0;
  sub.last_event = s.events_after;
  sub.scene_sent = {0, -1};  // the scene comes again with the latest maps
  maps_.erase({s.run, kSceneSlot});
  drop_unsubscribed_maps(s.run);
  if (s.map_window) {
    map_window_ = *s.map_window;
    maps_unacked_ = 0;  // a new window starts afresh (a reconnecting page's subscribe)
  }
  send_json({{"op", "subscribed"}, {"run", s.run}, {"streams", s.streams}, {"max_points", s.max_points}});
  if (sub.streams.count("state")) send_json({{"op", "state"}, {"run", s.run}, {"state", summary}});
  if (sub.streams.count("metrics")) on_metrics(s.run, server_.api->metrics_rows(s.run, sub.last_metrics + 1));
  if (sub.streams.count("events")) on_events(s.run, server_.api->events(s.run, sub.last_event));
  if (auto maps = server_.manager->latest_maps(s.run)) on_maps(s.run, maps);
}

void WsSession::write_next() {
  if (writing_ || closing_) return;
  if (!control_.empty()) {
    in_flight_ = std::move(control_.front());
    control_.pop_front();
    control_bytes_ -= in_flight_->size();
    ws_.text(true);
  } else if (!maps_.empty() && (map_window_ == 0 || maps_unacked_ < map_window_)) {
    // Round robin over the slots: the one after the last sent; a run's
    // scene before its values.
    auto it = maps_.upper_bound(last_map_);
    if (it == maps_.end()) it = maps_.begin();
    auto scene = maps_.find({it->first.first, kSceneSlot});
    if (scene != maps_.end()) it = scene;
    last_map_ = it->first;
    in_flight_ = std::move(it->second);
    maps_.erase(it);
    if (last_map_.second == kSceneSlot) {
      auto sub = subs_.find(last_map_.first);
      if (sub != subs_.end()) sub->second.scene_sent = {live::frame_scene_id(*in_flight_).value_or(0), sub->second.max_points};
    }
    ++maps_unacked_;
    ws_.binary(true);
  } else {
    return;
  }
  writing_ = true;
  ws_.async_write(asio::buffer(*in_flight_), beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
}

void WsSession::on_write(beast::error_code ec, std::size_t) {
  writing_ = false;
  in_flight_.reset();
  if (ec) {
    closing_ = true;
    return;
  }
  write_next();
}

void WsSession::close_slow() {
  spdlog::warn("ws {}: over {} bytes of unsent control messages: disconnected", session_id_,
               server_.options.control_backlog_bytes);
  closing_ = true;
  control_.clear();
  maps_.clear();
  ws_.async_close(websocket::close_reason(static_cast<websocket::close_code>(4000),
                                          "too slow: over " + std::to_string(server_.options.control_backlog_bytes) +
                                              " bytes of control messages unsent"),
                  [self = shared_from_this()](beast::error_code) {});
  arm_close_timer();
}

void WsSession::arm_close_timer() {
  close_timer_.expires_after(std::chrono::seconds(3));
  close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec) return;
    beast::error_code ignored;
    beast::get_lowest_layer(self->ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(self->ws_).close();
  });
}

}  // namespace affmap::server::net
