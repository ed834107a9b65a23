// The worker of a live run: its loop between the operators' commands, the
// run's steps, pause, stop and the end. Part of the run manager.

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include "engine/explore/perception_pipeline.h"
#include "server/live/command_error.h"
#include "server/live/live_map.h"
#include "server/live/run_manager.h"
#include "server/live/run_manager_parts.h"
#include "server/live/run_publisher.h"
#include "server/live/rviz_maps.h"
#include "server/run/open_run.h"

namespace affmap::server::live {
namespace {

/// The worker computes (an iteration, a command) while in scope: its live
/// map starts no view meanwhile.
class Computing {
 public:
  explicit Computing(LiveMap* live_map) : live_map_(live_map) {
    if (live_map_) live_map_->busy(true);
  }
  ~Computing() {
    if (live_map_) live_map_->busy(false);
  }
  Computing(const Computing&) = delete;
  Computing& operator=(const Computing&) = delete;

 private:
  LiveMap* live_map_;
};

}  // namespace

// ---- the worker ---------------------------------------------------------------------

void RunManager::announce_awaiting(std::int64_t id, std::int64_t iteration) {
  nlohmann::json action;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    action = registry_->at(id).last_action;
  }
  hub_.broadcast({{"op", "awaiting_label"}, {"run", id}, {"iteration", iteration}, {"action", action}});
}

void RunManager::work(std::shared_ptr<Live> live) {
  const std::int64_t id = live->id;
  // Exploration is batch work; the I/O threads that deliver its maps and
  // answer operators are not: they go first when the cores are busy. (On
  // Linux the nice value is per thread, and perception's helper threads,
  // created from this one, inherit it.)
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kWorkerNice) != 0) {
    spdlog::debug("run {}: could not lower the worker's priority", id);
  }
  std::unique_ptr<db::Store> store;
  auto set_status = [&](RunStatus status, const std::string& who, const std::string& reason) {
    store->set_status(id, status, who, reason);
    refresh(id, *store, true);
  };
  try {
    db::StoreOptions store_options;
    store_options.mark_interrupted = false;
    store = db::Store::open(options_.db_path, store_options);
    try {
      OpenedRun opened = open_stored_run(*store, id, StoredRunOpening{});
      Run& run = opened.run();
      std::unique_ptr<RvizMaps> rviz = rviz_maps_for(opened.robot(), id, opened.requirements());
      Publisher publisher(*this, id, *store, opened.requirements(),
                          required_colours(opened.stored_config(), opened.requirements()), rviz.get());
      // The live relevance map, where the robot streams views: its thread
      // publishes through the publisher, so it is declared after it (and
      // stopped before it goes).
      std::unique_ptr<LiveMap> live_map;
      if (options_.live_map.max_hz > 0 && run.robot().streams_views()) {
        live_map = std::make_unique<LiveMap>(
            id, run.robot(), engine::explore::make_describer(live_perception(opened.config().perception, options_.live_map)), run.explorer(),
            [&publisher](const LiveFrame& frame) { publisher.publish_live(frame); }, options_.live_map);
      }
      opened.listen(store.get(), {&publisher, live_map.get()});
      if (live_map) {
        spdlog::info("run {} live map: at most {} views a second, supervoxels: {}", id, options_.live_map.max_hz,
                     to_string(options_.live_map.supervoxels));
        live_map->busy(false);
      }
      {
        std::lock_guard<std::mutex> lock(live->m);
        live->state = Live::State::running;
        live->robot = &run.robot();
      }
      // Forgets the robot before it is destroyed (stop() may call cancel()).
      struct ForgetRobot {
        Live& live;
        ~ForgetRobot() {
          std::lock_guard<std::mutex> lock(live.m);
          live.robot = nullptr;
        }
      } forget_robot{*live};
      spdlog::info("run {} live at iteration {} of {}", id, opened.next_iteration(), opened.config().iterations);
      const std::int64_t iterations = opened.config().iterations;
      for (;;) {
        std::unique_lock<std::mutex> lock(live->m);
        if (!live->commands.empty()) {
          Live::Command command = std::move(live->commands.front());
          live->commands.pop_front();
          lock.unlock();
          nlohmann::json result;
          std::exception_ptr error;
          const Computing computing(live_map.get());
          try {
            result = command.apply(*store, run);
            if (live_map) live_map->update(run.explorer());
          } catch (const CommandError&) {
            error = std::current_exception();
          } catch (const db::StoreError& e) {
            if (e.kind() != db::StoreErrorKind::invalid && e.kind() != db::StoreErrorKind::not_found) {
              command.reply(nullptr, std::current_exception());
              throw;  // the run cannot go on: it fails
            }
            error = std::current_exception();
          } catch (...) {
            command.reply(nullptr, std::current_exception());
            throw;
          }
          bool labelled = false;
          {
            std::lock_guard<std::mutex> relock(live->m);
            if (live->awaiting && !run.awaiting_label()) {
              live->awaiting = false;
              labelled = true;
            }
          }
          if (labelled) refresh(id, *store, true);
          if (!error && result.is_null()) result = summary(id);
          command.reply(std::move(result), error);
          continue;
        }
        if (live->shutdown) {
          spdlog::info("run {} left running at iteration {}: the server stops", id, run.explorer().iteration());
          break;
        }
        if (live->stop_requested) {
          const std::string who = live->stop_origin, reason = live->stop_reason;
          lock.unlock();
          set_status(RunStatus::stopped, who, reason);
          break;
        }
        if (live->pause_requested && live->state == Live::State::running) {
          live->pause_requested = false;
          const std::string who = live->pause_origin, reason = live->pause_reason;
          live->state = Live::State::paused;
          lock.unlock();
          set_status(RunStatus::paused, who, reason);
          continue;
        }
        if (live->state == Live::State::paused) {
          live->cv.wait(lock, [&] {
            return !live->commands.empty() || live->shutdown || live->stop_requested ||
                   live->state != Live::State::paused;
          });
          continue;
        }
        if (run.awaiting_label()) {
          if (!live->awaiting) {
            live->awaiting = true;
            live->awaiting_since = Clock::now();
            lock.unlock();
            refresh(id, *store, true);
            announce_awaiting(id, run.explorer().iteration() + 1);
            continue;
          }
          auto waiting = [&] {
            return !live->commands.empty() || live->shutdown || live->stop_requested || live->pause_requested;
          };
          if (options_.label_timeout_s > 0) {
            const auto deadline = live->awaiting_since + std::chrono::duration_cast<Clock::duration>(
                                                             std::chrono::duration<double>(options_.label_timeout_s));
            if (!live->cv.wait_until(lock, deadline, waiting)) {
              live->pause_requested = true;
              live->pause_origin = "run";
              live->pause_reason = "no operator label within " + std::to_string(options_.label_timeout_s) + " s";
            }
          } else {
            live->cv.wait(lock, waiting);
          }
          continue;
        }
        if (live->awaiting) {
          live->awaiting = false;  // labelled
          lock.unlock();
          refresh(id, *store, true);
          continue;
        }
        if (run.explorer().iteration() >= iterations) {
          lock.unlock();
          set_status(RunStatus::finished, "run", "");
          break;
        }
        lock.unlock();
        try {
          const Computing computing(live_map.get());
          run.step();  // the listeners record and publish it
        } catch (const db::StoreError&) {
          throw;
        } catch (const Error& e) {
          // A physical robot's fault (a silent camera, a missing transform)
          // pauses the run for an operator, when the explorer can take a new
          // scene; anything else fails it.
          if (opened.robot().kind != RobotChoice::Kind::ros) throw;
          if (run.explorer().phase() == engine::explore::Phase::acting) {
            // The robot could not act (its primitive server is gone): the
            // target is set aside in this scene, nothing is learnt.
            core::Outcome outcome;
            outcome.status = core::OutcomeStatus::unreachable;
            outcome.reason = e.what();
            run.explorer().unreachable(outcome);
          }
          const auto phase = run.explorer().phase();
          if (phase != engine::explore::Phase::needs_observation && phase != engine::explore::Phase::ready) throw;
          spdlog::warn("run {} paused: robot: {}", id, e.what());
          {
            std::lock_guard<std::mutex> relock(live->m);
            live->state = Live::State::paused;
          }
          set_status(RunStatus::paused, "run", std::string("robot: ") + e.what());
        }
      }
    } catch (const std::exception& e) {
      spdlog::error("run {} failed: {}", id, e.what());
      try {
        set_status(RunStatus::failed, "run", e.what());
      } catch (const std::exception& f) {
        spdlog::error("run {}: could not record its failure: {}", id, f.what());
      }
    }
  } catch (const std::exception& e) {
    spdlog::error("run {}: its worker could not open the store: {}", id, e.what());
  }
  // No command is queued from now on; those still queued get an answer.
  std::deque<Live::Command> left;
  {
    std::lock_guard<std::mutex> lock(live->m);
    live->robot = nullptr;
    live->state = Live::State::ending;
    live->awaiting = false;
    left.swap(live->commands);
  }
  for (Live::Command& command : left) {
    command.reply(nullptr, std::make_exception_ptr(conflict("run " + std::to_string(id) +
                                                            " ended before the command could apply")));
  }
  if (store) {
    try {
      refresh(id, *store, true);
    } catch (const std::exception& e) {
      spdlog::warn("run {}: {}", id, e.what());
    }
  }
  // Last: once done, this thread touches no lock of the manager (reap_locked
  // joins it while holding mutex_).
  std::lock_guard<std::mutex> lock(live->m);
  live->state = Live::State::done;
  live->cv.notify_all();
}

}  // namespace affmap::server::live
