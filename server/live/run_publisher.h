#pragma once
/// @file
/// What a live run shows while it runs: after every choice and iteration,
/// its maps (to the hub's subscribers and, over ROS, to RViz), its metrics,
/// summary and new events; between them, the views its live map scored. Part of the run manager (server/live only); the
/// worker attaches it after the store's listener.

#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "db/store.h"
#include "engine/explore/explorer.h"
#include "server/live/run_manager.h"
#include "server/live/run_manager_parts.h"
#include "server/live/live_map.h"
#include "server/live/rviz_maps.h"
#include "server/run/store_listener.h"

namespace affmap::server::live {

/// Records every choice and every iteration of a live run for subscribers:
/// its maps, metrics, summary and new events.
class RunManager::Publisher final : public RunListener {
 public:
  Publisher(RunManager& manager, std::int64_t id, db::Store& store,
            std::vector<engine::explore::Requirement> requirements, std::vector<core::Rgb> colours,
            RvizMaps* rviz)
      : manager_(manager), id_(id), store_(store), requirements_(std::move(requirements)),
        colours_(std::move(colours)), rviz_(rviz) {}

  void on_action(const core::Action& action, const engine::explore::Explorer& explorer) override {
    publish_maps(explorer.iteration() + 1, action, explorer);
  }

  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override {
    const auto& interaction = report.interaction;
    publish_maps(interaction.iteration, interaction.action, explorer);
    nlohmann::json row = {{"iteration", interaction.iteration}};
    std::map<std::string, std::optional<double>> values;
    for (const db::Metric& m : iteration_metrics(report, explorer.scene().size())) {
      row[m.name] = metric_value(m.value);
      values[m.name] = m.value;
    }
    {
      std::lock_guard<std::mutex> lock(manager_.mutex_);
      Entry& e = manager_.registry_->at(id_);
      e.metrics = std::move(values);
      e.bootstrapping = explorer.bootstrapping();
    }
    manager_.hub_.metrics(id_, nlohmann::json::array({row}));
    manager_.refresh(id_, store_, false);
  }

 private:
  void publish_maps(std::int64_t iteration, const core::Action& action,
                    const engine::explore::Explorer& explorer) {
    const std::vector<ExtraLayer> layers = requirement_layers(requirements_, explorer, colours_);
    std::shared_ptr<const MapSource> maps;
    {
      std::lock_guard<std::mutex> publishing(publish_mutex_);
      // The same cloud as the last capture shares its scene: subscribers get
      // the geometry once per observed cloud, the values at every capture.
      maps = MapSource::capture(id_, iteration, explorer, action, layers, latest().get());
      if (!maps) return;
      record(maps, nlohmann::json{{"iteration", iteration},
                                  {"target", {action.target.x(), action.target.y(), action.target.z()}},
                                  {"normal", {action.normal.x(), action.normal.y(), action.normal.z()}},
                                  {"segment", action.segment_id},
                                  {"primitive", core::to_string(action.primitive)},
                                  {"arm", core::to_string(action.arm)}});
    }
    to_rviz(*maps);
  }

 public:
  /// A view scored by the run's live map (its own thread): published as the
  /// run's newest maps, flagged live.
  void publish_live(const LiveFrame& frame) {
    std::vector<ExtraLayer> layers;
    const auto& requirements = frame.scoring.requirements();
    for (std::size_t r = 0; r < requirements.size() && r < frame.maps.required.size(); ++r) {
      layers.push_back({requirements[r].name, r < colours_.size() ? colours_[r] : core::Rgb{245, 130, 48},
                        frame.maps.required[r].cast<float>()});
    }
    const ScoredScene scored{frame.scene, frame.maps.relevance, frame.maps.choice, frame.scoring.spec().name,
                             frame.scoring.spec().colour, true};
    std::shared_ptr<const MapSource> maps;
    {
      std::lock_guard<std::mutex> publishing(publish_mutex_);
      maps = MapSource::capture(id_, frame.iteration, scored, frame.target, -1, layers, latest().get());
      if (!maps) return;
      // Every view is a new scene: its frames are encoded here, at the live
      // map's priority, rather than by the I/O threads, which outrank the
      // run's worker (the scene at every point: the dashboard's default).
      maps->scene_frame(maps->scene().size());
      for (MapStream stream : kMapStreams) maps->frame(stream);
      record(maps, std::nullopt);
    }
    to_rviz(*maps);
  }

 private:
  /// The run's newest capture (numbers the next).
  std::shared_ptr<const MapSource> latest() const {
    std::lock_guard<std::mutex> lock(manager_.mutex_);
    return manager_.registry_->at(id_).maps;
  }

  /// Makes `maps` the run's newest (with the action it shows, if new) and
  /// sends it to the subscribers. Under publish_mutex_.
  void record(const std::shared_ptr<const MapSource>& maps, std::optional<nlohmann::json> action) {
    {
      std::lock_guard<std::mutex> lock(manager_.mutex_);
      Entry& e = manager_.registry_->at(id_);
      e.maps = maps;
      if (action) e.last_action = std::move(*action);
    }
    manager_.hub_.maps(id_, maps);
  }

  /// RViz's copy (outside publish_mutex_: the run's thread never waits for
  /// the live map's conversion to ROS messages).
  void to_rviz(const MapSource& maps) {
    if (!rviz_) return;
    try {
      rviz_->publish(maps);
    } catch (const Error& e) {
      spdlog::warn("run {}: maps for RViz not published: {}", id_, e.what());
    }
  }

  RunManager& manager_;
  std::int64_t id_;
  db::Store& store_;
  std::vector<engine::explore::Requirement> requirements_;
  std::vector<core::Rgb> colours_;
  RvizMaps* rviz_;
  /// Orders the captures of the run's thread and of its live map: each is
  /// numbered after the one before and reaches the subscribers in that order.
  std::mutex publish_mutex_;
};

}  // namespace affmap::server::live
