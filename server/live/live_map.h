#pragma once
/// @file
/// The live relevance map of a run between its actions: while the run waits
/// (the robot moving, an operator thinking, a pause), the newest view the
/// robot's sensors delivered is described and scored with a copy of the
/// run's current classifier, on a thread of its own, and published. It
/// never touches the run's explorer (the copy is taken on the run's thread
/// at every iteration and command), so it never changes what the run learns;
/// it starts no view while the run's thread computes, and runs at the
/// lowest priority, so that it does not delay an iteration.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <Eigen/Core>

#include "engine/explore/perception_pipeline.h"
#include "engine/explore/scene.h"
#include "engine/explore/scoring.h"
#include "robot/robot.h"
#include "server/run/run.h"

namespace affmap::server::live {

/// Which supervoxels the live map describes its views with.
enum class LiveSupervoxels {
  /// The organised method (engine/perception/supervoxels.h) with the run's
  /// resolutions and importances, whatever method the run's config names:
  /// PCL's result bit for bit, about four times faster on a Kinect frame;
  /// an unorganised view falls back to PCL's.
  organised,
  /// Exactly the run's own perception: the live map shows what the run's
  /// next iteration would, at the rate its method allows.
  run,
};

/// "organised" or "run".
const char* to_string(LiveSupervoxels supervoxels);
/// @throw affmap::Error naming the value and the two accepted
LiveSupervoxels live_supervoxels_from_string(const std::string& name);

struct LiveMapOptions {
  /// Views scored per second at most (0: the live map is off). Range 0 or
  /// [0.1, 120].
  double max_hz = 30;
  LiveSupervoxels supervoxels = LiveSupervoxels::organised;
  /// @throw affmap::Error naming the value
  void validate() const;
};

/// The perception the live map describes views with: the run's, with its
/// supervoxel method replaced as `options.supervoxels` says.
engine::explore::PerceptionOptions live_perception(const engine::explore::PerceptionOptions& run,
                                                   const LiveMapOptions& options);

/// One view scored.
struct LiveFrame {
  const engine::explore::Scene& scene;
  const engine::explore::Scoring::Maps& maps;
  const engine::explore::Scoring& scoring;
  /// The iteration to come (the run's next).
  std::int64_t iteration = 0;
  /// Where the robot acts now, if it does.
  std::optional<Eigen::Vector3f> target;
  /// The robot's number of the view.
  std::uint64_t view = 0;
  /// Milliseconds describing and scoring it took.
  double describe_ms = 0, score_ms = 0;
};

/// Threads: the constructor, the listener calls, busy() and update() come
/// from the run's thread; the publisher is called on the live map's own
/// thread; stats() from any thread.
class LiveMap final : public RunListener {
 public:
  using Publish = std::function<void(const LiveFrame&)>;

  /// Starts the thread (the run's thread counts as busy until busy(false)).
  /// @param robot streams views (Robot::streams_views()); must outlive this
  /// @param describe the run's perception pipeline (a copy of the
  ///        configuration; it must be callable from another thread)
  /// @param explorer its scoring now is the first used
  /// @param publish receives every view scored; what it throws is logged
  LiveMap(std::int64_t run, robot::Robot& robot, engine::explore::SceneDescriber describe,
          const engine::explore::Explorer& explorer, Publish publish, LiveMapOptions options = {});
  /// Stops the thread and waits for it (at most one view's work).
  ~LiveMap() override;
  LiveMap(const LiveMap&) = delete;
  LiveMap& operator=(const LiveMap&) = delete;

  /// The run's thread computes (an iteration, a command: true) or waits
  /// (false). No view is started while it computes, except while it waits
  /// for the robot (on_robot).
  void busy(bool computing);
  /// Takes the explorer's scoring as it stands (after a command changed its model).
  void update(const engine::explore::Explorer& explorer);

  void on_action(const core::Action& action, const engine::explore::Explorer& explorer) override;
  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;
  void on_robot(bool waiting) override;

  struct Stats {
    std::uint64_t published = 0;
    /// Views the robot delivered that were never scored (a newer came first).
    std::uint64_t skipped = 0;
    std::uint64_t failed = 0;
  };
  Stats stats() const;

 private:
  void work();
  bool open_locked() const { return !computing_ || robot_waiting_; }

  std::int64_t run_;
  robot::Robot& robot_;
  engine::explore::SceneDescriber describe_;
  Publish publish_;
  LiveMapOptions options_;

  mutable std::mutex m_;  // guards everything below (the run's thread and the live thread)
  std::condition_variable cv_;  // with m_: the gate opens, the scoring changes, stop
  bool stop_ = false;
  bool computing_ = true, robot_waiting_ = false;
  std::shared_ptr<const engine::explore::Scoring> scoring_;
  std::uint64_t scoring_version_ = 1;
  std::int64_t iteration_ = 1;
  std::optional<Eigen::Vector3f> target_;
  Stats stats_;

  std::thread thread_;  // last: started once everything above is set
};

}  // namespace affmap::server::live
