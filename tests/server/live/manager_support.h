#pragma once
// What the run manager's tests share: a hub that records what subscribers
// would have been sent, the options of a manager on a temporary store, a
// preset push run, and waiting for a run's summary.

#include <chrono>
#include <cstdint>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/live/command_error.h"
#include "server/live/hub.h"
#include "server/live/run_manager.h"
#include "tests/support/temp_dir.h"

namespace affmap::server::live::manager_test {

inline const std::string kPresets = std::string(AFFMAP_SOURCE_DIR) + "/configs/experiments";

/// One capture as a subscriber of its maps would see it.
struct Capture {
  std::int64_t run = 0, iteration = 0;
  std::uint32_t sequence = 0;
  std::uint64_t scene = 0;
  bool target = false, live = false;
};

/// What subscribers would have been sent, in order.
class RecordingHub final : public Hub {
 public:
  void state(std::int64_t run, const nlohmann::json& summary, bool to_everyone) override {
    std::lock_guard<std::mutex> lock(m);
    states.push_back({{"run", run}, {"summary", summary}, {"to_everyone", to_everyone}});
  }
  void metrics(std::int64_t run, const nlohmann::json& rows) override {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& r : rows) metric_rows.push_back({{"run", run}, {"iteration", r.at("iteration")}});
  }
  void events(std::int64_t run, const nlohmann::json& events) override {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& e : events) event_kinds.push_back(std::to_string(run) + ":" + e.at("kind").get<std::string>());
  }
  void maps(std::int64_t run, const std::shared_ptr<const MapSource>& maps) override {
    std::lock_guard<std::mutex> lock(m);
    if (!maps) return;
    map_iterations.push_back({run, maps->iteration()});
    captures.push_back({run, maps->iteration(), maps->sequence(), maps->scene_id(), maps->target().has_value(),
                        maps->live()});
  }
  void broadcast(const nlohmann::json& message) override {
    std::lock_guard<std::mutex> lock(m);
    broadcasts.push_back(message);
  }

  /// The broadcasts whose "op" is `op`.
  std::vector<nlohmann::json> broadcasts_of(const std::string& op) {
    std::lock_guard<std::mutex> lock(m);
    std::vector<nlohmann::json> out;
    for (const auto& b : broadcasts) {
      if (b.value("op", "") == op) out.push_back(b);
    }
    return out;
  }

  std::mutex m;
  std::vector<nlohmann::json> states, metric_rows, broadcasts;
  std::vector<std::string> event_kinds;
  std::vector<std::pair<std::int64_t, std::int64_t>> map_iterations;
  std::vector<Capture> captures;
};

inline ManagerOptions options(const testing::TempDir& dir) {
  ManagerOptions o;
  o.db_path = dir.file("runs.db");
  o.presets_dir = kPresets;
  o.code_version = "test";
  o.owner_check_s = 0;
  return o;
}

/// A push run of the preset, `iterations` long, the ground truth only at its
/// last (these tests read no metric).
inline CreateRequest push(std::int64_t iterations, bool start) {
  CreateRequest r;
  r.preset = "push";
  r.config = {{"iterations", iterations}, {"metrics_every", 1000}};
  r.name = "push";
  r.start = start;
  return r;
}

/// Waits (up to 180 s) until `ok(summary)` holds; the last summary.
template <typename Ok>
nlohmann::json wait_for(const RunManager& manager, std::int64_t id, Ok ok) {
  using namespace std::chrono_literals;
  const auto deadline = std::chrono::steady_clock::now() + 180s;
  nlohmann::json s = manager.summary(id);
  while (!ok(s) && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    s = manager.summary(id);
  }
  EXPECT_TRUE(ok(s)) << "gave up waiting; last summary " << s.dump();
  return s;
}

inline std::string status_of(const nlohmann::json& s) { return s.at("status").get<std::string>(); }

/// The CommandError `fn` throws (its kind and detail), or a failure.
template <typename Fn>
std::pair<CommandError::Kind, nlohmann::json> refusal(Fn fn) {
  try {
    fn();
  } catch (const CommandError& e) {
    return {e.kind(), e.detail()};
  }
  ADD_FAILURE() << "not refused";
  return {CommandError::Kind::unavailable, nullptr};
}

/// A Reply whose answer (or error) a future holds.
class Answer {
 public:
  Reply reply() {
    return [this](nlohmann::json result, std::exception_ptr error) {
      if (error) promise_.set_exception(error);
      else promise_.set_value(std::move(result));
    };
  }
  /// The answer, waiting up to 120 s; a failure (and null) when none came.
  nlohmann::json get() {
    if (future_.wait_for(std::chrono::seconds(120)) != std::future_status::ready) {
      ADD_FAILURE() << "no answer within 120 s";
      return nullptr;
    }
    return future_.get();
  }
  /// The refusal the answer is (its kind, what it says), or nothing when
  /// it is a result (which this takes: result() has it).
  std::optional<std::pair<CommandError::Kind, std::string>> refusal() {
    try {
      result_ = get();
    } catch (const CommandError& e) {
      return std::make_pair(e.kind(), std::string(e.what()));
    }
    return std::nullopt;
  }
  /// The result refusal() took.
  const nlohmann::json& result() const { return result_; }

 private:
  nlohmann::json result_;
  std::promise<nlohmann::json> promise_;
  std::future<nlohmann::json> future_ = promise_.get_future();
};

}  // namespace affmap::server::live::manager_test
