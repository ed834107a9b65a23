#include "server/live/live_map.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <utility>

#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "engine/explore/explorer.h"

namespace affmap::server::live {
namespace {

using Clock = std::chrono::steady_clock;

/// The live map's thread yields to everything else of the process: the run's
/// worker (nice 5) and the I/O threads (the process's own).
constexpr int kLiveNice = 19;
/// How long the thread waits for a view before it looks at its state again.
constexpr double kViewWaitSeconds = 0.1;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

const char* to_string(LiveSupervoxels supervoxels) {
  return supervoxels == LiveSupervoxels::run ? "run" : "organised";
}

LiveSupervoxels live_supervoxels_from_string(const std::string& name) {
  if (name == "organised") return LiveSupervoxels::organised;
  if (name == "run") return LiveSupervoxels::run;
  throw Error("live map supervoxels must be \"organised\" or \"run\", got \"" + name + "\"");
}

engine::explore::PerceptionOptions live_perception(const engine::explore::PerceptionOptions& run,
                                                   const LiveMapOptions& options) {
  engine::explore::PerceptionOptions live = run;
  if (options.supervoxels == LiveSupervoxels::organised) {
    live.supervoxels.method = engine::perception::SupervoxelMethod::organised;
  }
  return live;
}

void LiveMapOptions::validate() const {
  if (!(max_hz == 0.0 || (max_hz >= 0.1 && max_hz <= 120.0))) {
    throw Error("live map rate must be 0 (off) or in [0.1, 120] Hz, got " + std::to_string(max_hz));
  }
  if (supervoxels != LiveSupervoxels::organised && supervoxels != LiveSupervoxels::run) {
    throw Error("live map supervoxels must be organised or run, got " +
                std::to_string(static_cast<int>(supervoxels)));
  }
}

LiveMap::LiveMap(std::int64_t run, robot::Robot& robot, engine::explore::SceneDescriber describe,
                 const engine::explore::Explorer& explorer, Publish publish, LiveMapOptions options)
    : run_(run), robot_(robot), describe_(std::move(describe)), publish_(std::move(publish)), options_(options) {
  options_.validate();
  AFFMAP_CHECK(describe_ && publish_);
  scoring_ = std::make_shared<const engine::explore::Scoring>(explorer.scoring());
  iteration_ = explorer.iteration() + 1;
  thread_ = std::thread([this] { work(); });
}

LiveMap::~LiveMap() {
  {
    std::lock_guard<std::mutex> lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void LiveMap::busy(bool computing) {
  {
    std::lock_guard<std::mutex> lock(m_);
    computing_ = computing;
  }
  cv_.notify_all();
}

void LiveMap::update(const engine::explore::Explorer& explorer) {
  auto scoring = std::make_shared<const engine::explore::Scoring>(explorer.scoring());
  {
    std::lock_guard<std::mutex> lock(m_);
    scoring_ = std::move(scoring);
    ++scoring_version_;
    iteration_ = explorer.iteration() + 1;
  }
  cv_.notify_all();
}

void LiveMap::on_action(const core::Action& action, const engine::explore::Explorer& /*explorer*/) {
  std::lock_guard<std::mutex> lock(m_);
  target_ = action.target;
}

void LiveMap::on_iteration(const IterationReport& /*report*/, const engine::explore::Explorer& explorer) {
  {
    std::lock_guard<std::mutex> lock(m_);
    target_.reset();
  }
  update(explorer);
}

void LiveMap::on_robot(bool waiting) {
  {
    std::lock_guard<std::mutex> lock(m_);
    robot_waiting_ = waiting;
  }
  cv_.notify_all();
}

LiveMap::Stats LiveMap::stats() const {
  std::lock_guard<std::mutex> lock(m_);
  return stats_;
}

void LiveMap::work() {
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), kLiveNice) != 0) {
    spdlog::debug("run {}: could not lower the live map's priority", run_);
  }
  const auto period = options_.max_hz > 0 ? std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(1.0 / options_.max_hz))
                                          : Clock::duration::zero();
  std::uint64_t last_view = 0;
  // The last view described, kept to score it again when the classifier
  // changes before a new view comes (a pause's relabel, an iteration).
  std::shared_ptr<const engine::explore::Scene> last_scene;
  std::uint64_t last_scene_view = 0, scored_version = 0;
  Clock::time_point next_start = Clock::now();
  auto failed = [&](const std::string& what) {
    std::uint64_t count;
    {
      std::lock_guard<std::mutex> lock(m_);
      count = ++stats_.failed;
    }
    // The first failure and then one in a hundred: a camera that sends bad
    // clouds at 30 Hz must not flood the log.
    if (count == 1 || count % 100 == 0) spdlog::warn("run {}: live map: {} ({} so far)", run_, what, count);
  };
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(m_);
      cv_.wait(lock, [&] { return stop_ || open_locked(); });
      if (stop_) return;
      if (period != Clock::duration::zero() && cv_.wait_until(lock, next_start, [&] { return stop_; })) return;
    }
    std::optional<robot::Robot::View> view;
    try {
      view = robot_.next_view(last_view, kViewWaitSeconds);
    } catch (const std::exception& e) {
      failed(e.what());
      std::unique_lock<std::mutex> lock(m_);
      if (cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return stop_; })) return;
      continue;
    }
    std::shared_ptr<const engine::explore::Scoring> scoring;
    std::uint64_t version;
    std::int64_t iteration;
    std::optional<Eigen::Vector3f> target;
    {
      std::lock_guard<std::mutex> lock(m_);
      if (stop_) return;
      // The run's thread computes again: the view waits (a newer one replaces it).
      if (!open_locked()) continue;
      scoring = scoring_;
      version = scoring_version_;
      iteration = iteration_;
      target = target_;
      if (view && last_view > 0 && view->sequence > last_view + 1) stats_.skipped += view->sequence - last_view - 1;
    }
    if (!view && (!last_scene || version == scored_version)) continue;
    try {
      const auto start = Clock::now();
      next_start = start + period;
      double describe_ms = 0;
      if (view) {
        last_view = view->sequence;
        last_scene = std::make_shared<const engine::explore::Scene>(describe_(std::move(view->observation)));
        last_scene_view = last_view;
        describe_ms = ms_since(start);
      }
      const auto scored = Clock::now();
      const engine::explore::Scoring::Maps maps = scoring->score(*last_scene);
      scored_version = version;
      LiveFrame frame{*last_scene, maps, *scoring, iteration, target, last_scene_view, describe_ms, ms_since(scored)};
      publish_(frame);
      std::lock_guard<std::mutex> lock(m_);
      ++stats_.published;
    } catch (const std::exception& e) {
      failed(e.what());
    }
  }
}

}  // namespace affmap::server::live
