// WebSocket load client for scripts/bench-server: N clients subscribed to a
// run's map streams, counting value frames (maps), the ones skipped (gaps in
// their capture numbers), their delivery latency (the frame's capture time
// against this machine's clock) and the scene frames. Prints one JSON object.
// The maps a subscription brings were captured before it, waiting for a
// subscriber: they count as received, not in the latencies or the rate.
//
//   affmap_ws_load --port P --token T --run ID [--clients 20] [--seconds 20]
//                  [--max-points 5000] [--streams scene,relevance,choice,affordances]
//                  [--threads 1]
//
// With --threads N the clients' reads run on N threads (each client keeps
// one read in flight, so its own handlers never run concurrently): one
// thread reads the twenty sockets in turn, which delays the last client's
// frames by the time it takes to read the others' megabyte scenes.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

std::uint32_t now_ms32() {
  return static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count() &
      0xFFFFFFFFu);
}

struct Options {
  int port = 0, clients = 20;
  std::string token, streams = "scene,relevance,choice,affordances";
  long long run = 0;
  double seconds = 20;
  int max_points = 5000;
  int threads = 1;
};

class Client : public std::enable_shared_from_this<Client> {
 public:
  Client(asio::io_context& ioc, const Options& o, std::chrono::steady_clock::time_point stop)
      : ws_(ioc), options_(o), stop_(stop) {}

  void start() {
    tcp::resolver resolver(ws_.get_executor());
    auto results = resolver.resolve("127.0.0.1", std::to_string(options_.port));
    beast::get_lowest_layer(ws_).connect(*results.begin());
    ws_.set_option(websocket::stream_base::decorator([this](websocket::request_type& req) {
      req.set(beast::http::field::authorization, "Bearer " + options_.token);
    }));
    ws_.read_message_max(64 << 20);
    ws_.handshake("127.0.0.1:" + std::to_string(options_.port), "/ws");
    beast::flat_buffer hello;
    ws_.read(hello);
    nlohmann::json streams = nlohmann::json::array();
    std::size_t start = 0;
    while (start <= options_.streams.size()) {
      std::size_t end = options_.streams.find(',', start);
      if (end == std::string::npos) end = options_.streams.size();
      streams.push_back(options_.streams.substr(start, end - start));
      start = end + 1;
    }
    ws_.text(true);
    ws_.write(asio::buffer(nlohmann::json{{"op", "subscribe"},
                                          {"run", options_.run},
                                          {"streams", streams},
                                          {"max_points", options_.max_points}}
                               .dump()));
    read();
  }

  std::vector<std::uint32_t> latencies;
  // The connection's first scene on its way (its first megabyte, while TCP
  // grows the connection's windows) and the value frames on it, apart; after
  // it, the value frames of a capture on a new scene (behind its scene frame)
  // and of a capture on the scene of the one before; the scene frames' own
  // latencies (their geometry's capture → received).
  std::vector<std::uint32_t> first_scene_latencies, first_scene_map_latencies;
  std::vector<std::uint32_t> new_scene_latencies, same_scene_latencies, scene_latencies;
  std::uint64_t first_scene = 0;
  std::uint64_t last_scene[8] = {};  // per stream
  std::size_t maps = 0, scenes = 0, scene_bytes = 0, skipped = 0;
  std::uint32_t last_sequence[8] = {};
  double first = -1, last = -1;  // the subscription's and the last counted map's time
  std::uint32_t subscribed_ms = 0;

 private:
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      const auto now = std::chrono::steady_clock::now();
      const char* data = static_cast<const char*>(self->buffer_.cdata().data());
      if (self->ws_.got_text() && self->first < 0 &&
          std::string_view(data, self->buffer_.size()).find("\"op\":\"subscribed\"") != std::string_view::npos) {
        // The clock starts at the subscription.
        self->first = std::chrono::duration<double>(now.time_since_epoch()).count();
        self->subscribed_ms = now_ms32();
      } else if (!self->ws_.got_text() && self->buffer_.size() >= 80 && std::memcmp(data, "AFS2", 4) == 0) {
        ++self->scenes;
        self->scene_bytes += self->buffer_.size();
        std::uint32_t published;
        std::memcpy(&published, data + 36, 4);
        if (self->first >= 0 && static_cast<std::int32_t>(published - self->subscribed_ms) >= 0) {
          std::uint64_t scene;
          std::memcpy(&scene, data + 24, 8);
          if (!self->first_scene) self->first_scene = scene;
          (scene == self->first_scene ? self->first_scene_latencies : self->scene_latencies)
              .push_back(now_ms32() - published);
        }
      } else if (!self->ws_.got_text() && self->buffer_.size() >= 64 && std::memcmp(data, "AFV2", 4) == 0) {
        // A value frame: its capture time, and its capture number (a gap
        // in a stream is maps this client skipped).
        std::uint32_t published, sequence;
        std::memcpy(&published, data + 36, 4);
        std::memcpy(&sequence, data + 60, 4);
        const auto stream = static_cast<unsigned char>(data[4]);
        std::uint32_t& previous = self->last_sequence[stream & 7];
        const double t = std::chrono::duration<double>(now.time_since_epoch()).count();
        // The maps the subscription sends were captured before it: they
        // were waiting, not on their way.
        if (self->first >= 0 && static_cast<std::int32_t>(published - self->subscribed_ms) >= 0) {
          self->latencies.push_back(now_ms32() - published);
          std::uint64_t scene;
          std::memcpy(&scene, data + 24, 8);
          if (!self->first_scene || scene == self->first_scene) {
            self->first_scene_map_latencies.push_back(self->latencies.back());
          } else {
            (scene != self->last_scene[stream & 7] ? self->new_scene_latencies : self->same_scene_latencies)
                .push_back(self->latencies.back());
          }
          ++self->maps;
          self->last = t;
          if (previous && sequence > previous + 1) self->skipped += sequence - previous - 1;
        }
        previous = sequence;
        std::memcpy(&self->last_scene[stream & 7], data + 24, 8);
      }
      self->buffer_.consume(self->buffer_.size());
      if (now >= self->stop_) {
        beast::error_code ignored;
        beast::get_lowest_layer(self->ws_).close();
        return;
      }
      self->read();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  Options options_;
  std::chrono::steady_clock::time_point stop_;
  beast::flat_buffer buffer_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--port") o.port = std::stoi(value);
    else if (key == "--token") o.token = value;
    else if (key == "--run") o.run = std::stoll(value);
    else if (key == "--clients") o.clients = std::stoi(value);
    else if (key == "--seconds") o.seconds = std::stod(value);
    else if (key == "--max-points") o.max_points = std::stoi(value);
    else if (key == "--streams") o.streams = value;
    else if (key == "--threads") o.threads = std::max(1, std::stoi(value));
    else {
      std::fprintf(stderr, "affmap_ws_load: unknown option %s\n", key.c_str());
      return 2;
    }
  }
  if (!o.port || o.token.empty() || !o.run) {
    std::fprintf(stderr, "affmap_ws_load: --port, --token and --run are required\n");
    return 2;
  }
  asio::io_context ioc;
  const auto stop = std::chrono::steady_clock::now() +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(o.seconds));
  std::vector<std::shared_ptr<Client>> clients;
  for (int i = 0; i < o.clients; ++i) {
    clients.push_back(std::make_shared<Client>(ioc, o, stop));
    clients.back()->start();
  }
  asio::steady_timer timer(ioc, stop + std::chrono::seconds(2));
  timer.async_wait([&](beast::error_code) { ioc.stop(); });
  std::vector<std::thread> readers;
  for (int i = 1; i < o.threads; ++i) readers.emplace_back([&ioc] { ioc.run(); });
  ioc.run();
  for (std::thread& t : readers) t.join();
  std::vector<double> rates;
  std::vector<std::uint32_t> all, first_scene, first_scene_maps, steady, new_scene, same_scene, scene_frames;
  std::size_t scenes = 0, scene_bytes = 0, skipped = 0;
  auto append = [](std::vector<std::uint32_t>& to, const std::vector<std::uint32_t>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (const auto& c : clients) {
    rates.push_back(c->last > c->first && c->first >= 0 ? c->maps / (c->last - c->first) : 0.0);
    append(all, c->latencies);
    append(first_scene, c->first_scene_latencies);
    append(first_scene_maps, c->first_scene_map_latencies);
    append(new_scene, c->new_scene_latencies);
    append(same_scene, c->same_scene_latencies);
    append(steady, c->new_scene_latencies);
    append(steady, c->same_scene_latencies);
    append(scene_frames, c->scene_latencies);
    scenes += c->scenes;
    scene_bytes += c->scene_bytes;
    skipped += c->skipped;
  }
  std::sort(rates.begin(), rates.end());
  auto quantile = [](std::vector<std::uint32_t>& v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? -1.0 : double(v[static_cast<std::size_t>(q * (v.size() - 1))]);
  };
  auto at = [&](double q) { return quantile(all, q); };
  std::printf("%s\n", nlohmann::json{{"rate_min", rates.empty() ? 0 : rates.front()},
                                     {"rate_median", rates.empty() ? 0 : rates[rates.size() / 2]},
                                     {"latency_median", at(0.5)},
                                     {"latency_p95", at(0.95)},
                                     {"maps", all.size()},
                                     {"skipped", skipped},
                                     {"scenes", scenes},
                                     {"scene_bytes", scene_bytes},
                                     {"first_scene_maps", first_scene_maps.size()},
                                     {"first_scene_maps_p95", quantile(first_scene_maps, 0.95)},
                                     {"first_scene_p95", quantile(first_scene, 0.95)},
                                     {"steady_maps", steady.size()},
                                     {"steady_median", quantile(steady, 0.5)},
                                     {"steady_p95", quantile(steady, 0.95)},
                                     {"new_scene_maps", new_scene.size()},
                                     {"new_scene_p95", quantile(new_scene, 0.95)},
                                     {"same_scene_p95", quantile(same_scene, 0.95)},
                                     {"scene_latency_median", quantile(scene_frames, 0.5)},
                                     {"scene_latency_p95", quantile(scene_frames, 0.95)}}
                          .dump()
                          .c_str());
  return 0;
}
