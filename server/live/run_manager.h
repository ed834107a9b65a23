#pragma once
/// @file
/// The server's runs: creates them from a config, runs each live one on its
/// own worker thread, takes the operators' commands (start, pause, resume,
/// stop, label, relabel, annotate), records every command as an event, and
/// tells the hub what subscribers should see. Thread-safe: the API threads
/// call it concurrently.
///
/// Each run's worker owns its Store connection and is the only writer of its
/// run while live; commands that must not interleave with an iteration
/// (operator label, relabel of a live run) are queued to the worker and
/// answered through a callback once durable. Pause and stop take effect
/// after the current iteration completes.

#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "engine/core/label.h"
#include "server/live/hub.h"
#include "server/live/live_map.h"
#include "server/live/map_frame.h"
#include "server/run/robot_factory.h"

namespace affmap::server::live {

struct RunEntry;
class RunRegistry;
class Presets;

/// A required affordance's model as a request names it: a run of this
/// server (its model after its last iteration) or a model state.
struct RequirementRef {
  std::optional<std::int64_t> run;
  nlohmann::json model;  ///< null when `run` is given
};

/// POST /api/runs, checked for its shape (server/api): what the manager
/// still checks is what the fields mean (a preset that exists, a config
/// that builds, a required run of the right affordance).
struct CreateRequest {
  std::optional<std::string> preset;
  /// The config, or what overrides the preset's (null when absent).
  nlohmann::json config;
  std::optional<std::string> name;
  std::optional<std::vector<std::string>> tags;
  std::optional<std::string> notes;
  bool start = false;
  /// config.requirements, by affordance name.
  std::map<std::string, RequirementRef> requirements;
};

struct ManagerOptions {
  std::string db_path;
  /// Folder of the experiment presets (configs/experiments).
  std::string presets_dir;
  /// The robot runs use ("sim": each run has its own simulated world).
  RobotChoice robot;
  /// The folders whose files a client's config may name (client_paths.h);
  /// empty: default_data_roots(db_path).
  std::vector<std::filesystem::path> data_roots;
  /// Seconds a run waits for an operator's label before it pauses (0: forever).
  double label_timeout_s = 0;
  /// Seconds between two checks of the owners of runs the store says are
  /// `running` and no worker of this server drives (0: only when listed or
  /// resumed).
  double owner_check_s = 5;
  /// The live relevance map between actions of runs whose robot streams
  /// views (over ROS): views scored per second at most, 0 off.
  LiveMapOptions live_map;
  /// affmap version and revision, kept with each run.
  std::string code_version;
};

/// A command's answer, called once from whichever thread completes it: the
/// JSON result, or an error (a CommandError, or another affmap::Error).
using Reply = std::function<void(nlohmann::json result, std::exception_ptr error)>;

class RunManager {
 public:
  /// Opens the store (marking interrupted the runs of dead processes), reads
  /// the presets and every run's summary.
  /// @throw affmap::Error / db::StoreError when the store or a preset cannot be read
  RunManager(ManagerOptions options, Hub& hub);
  /// Stops every worker after its current iteration; live runs stay
  /// `running` in the store and are found interrupted at the next start.
  ~RunManager();
  RunManager(const RunManager&) = delete;
  RunManager& operator=(const RunManager&) = delete;

  /// Waits for every worker to end its current iteration and exit (as the
  /// destructor). Commands are refused afterwards.
  void shutdown();

  // ---- reads (from memory) -------------------------------------------------
  /// {"runs": [summary, ...]} newest first, serialised (shared until a change).
  std::shared_ptr<const std::string> runs_body() const;
  std::vector<nlohmann::json> summaries() const;
  /// @throw CommandError 404
  nlohmann::json summary(std::int64_t id) const;
  /// The summary plus config and last action. @throw CommandError 404
  nlohmann::json details(std::int64_t id) const;
  /// {"presets": [...]}
  const nlohmann::json& presets() const;
  /// The run's newest maps: the live ones, or for a run that has not
  /// iterated in this server's life its last stored scene scored by its last
  /// classifier (rebuilt once, then kept); nullptr when none.
  /// @throw CommandError 404 (unknown run)
  std::shared_ptr<const MapSource> latest_maps(std::int64_t id) const;
  /// Runs in the store; runs live in this server.
  std::size_t run_count() const;
  std::size_t live_count() const;
  const ManagerOptions& options() const { return options_; }
  /// Runs the store says are `running` and no worker of this server drives
  /// (another server's, or a dead one's): marks interrupted those whose
  /// owner is gone (killed, even unreaped) and takes in what the store now
  /// says of each, so that no crash leaves a run stuck. The listing calls it,
  /// and so does a sweep every owner_check_s. Cheap when there is none.
  void recheck_owners();

  // ---- commands --------------------------------------------------------------
  /// POST /api/runs. @return the summary. @throw CommandError 400 naming the field
  nlohmann::json create(const CreateRequest& request, const std::string& origin);
  /// @throw CommandError 404, 409 naming the status
  nlohmann::json start(std::int64_t id, const std::string& origin, const std::string& reason);
  nlohmann::json pause(std::int64_t id, const std::string& origin, const std::string& reason);
  /// `reply` gets the summary once the run is running again.
  /// @throw CommandError 404, 409 — before anything is queued
  void resume(std::int64_t id, const std::string& origin, const std::string& reason, Reply reply);
  nlohmann::json stop(std::int64_t id, const std::string& origin, const std::string& reason);
  /// PATCH /api/runs/{id}. @throw CommandError 400, 404
  nlohmann::json annotate(std::int64_t id, const std::optional<std::string>& name,
                          const std::optional<std::vector<std::string>>& tags,
                          const std::optional<std::string>& notes, const std::string& origin);
  /// The operator's answer; `reply` gets the summary once the iteration is durable.
  /// @throw CommandError 404, 409 (not awaiting a label) — before anything is queued
  void label(std::int64_t id, core::Label label, const std::string& origin, Reply reply);
  /// Corrects the sample of an iteration; `reply` gets {"sample", "run"}.
  /// @throw CommandError 404, 409 — when known before queuing
  void relabel(std::int64_t id, std::int64_t iteration, core::Label label, const std::string& who,
               const std::string& reason, Reply reply);
  /// @throw CommandError 404, 409 (live)
  void remove(std::int64_t id, const std::string& origin);

 private:
  struct Live;
  using Entry = RunEntry;
  class Publisher;

  nlohmann::json summary_locked(const Entry& entry) const;
  void refresh(std::int64_t id, db::Store& store, bool status_changed);
  void publish_events(std::int64_t id, db::Store& store);
  void spawn(std::int64_t id);
  /// The live run and its stored status.
  /// @throw CommandError 404; 409 "run N is STATUS" + not_live when it is not live
  /// (The run's owner is re-checked first when this server does not drive it.)
  std::pair<std::shared_ptr<Live>, std::string> live_run(std::int64_t id, const std::string& not_live);
  /// @throw CommandError 409 when the robot is a physical one another live run drives
  void require_robot_free_locked(std::int64_t id) const;
  void begin(std::int64_t id, const std::string& who, const std::string& command, const std::string& reason);
  void work(std::shared_ptr<Live> live);
  /// Asks every session for run `id`'s label of `iteration` (with the action
  /// it shows): when the run begins to wait for it, and again when a paused
  /// run that waits for it resumes. Takes mutex_.
  void announce_awaiting(std::int64_t id, std::int64_t iteration);
  void reap_locked();
  /// recheck_owners(), and run `id`'s record read again in any case
  /// (another server may have marked it).
  void recheck_owner(std::int64_t id);
  void sweep_owners_until_shutdown();

  ManagerOptions options_;
  Hub& hub_;
  std::unique_ptr<const Presets> presets_;

  /// Guards registry_, live_ and shut_down_. Lock order:
  /// writer_mutex_, events_mutex_, mutex_, then a Live::m.
  mutable std::mutex mutex_;
  /// The runs this server knows (run_registry.h).
  std::unique_ptr<RunRegistry> registry_;
  std::map<std::int64_t, std::shared_ptr<Live>> live_;
  bool shut_down_ = false;
  /// Wakes the owners' sweep (with mutex_) when the manager shuts down.
  std::condition_variable sweep_cv_;
  std::thread sweeper_;

  /// The manager's own connection (create, annotate, status of idle runs).
  std::mutex writer_mutex_;  // guards writer_ (taken before the others)
  std::unique_ptr<db::Store> writer_;
  /// Serialises publish_events, so that the events of a run go out once
  /// each and in order, whichever thread publishes them.
  std::mutex events_mutex_;
};

}  // namespace affmap::server::live
