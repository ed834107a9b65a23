#include "server/live/rviz_maps.h"

#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "engine/explore/explorer.h"
#include "robot/ros/ros_map_publisher.h"

namespace affmap::server::live {

std::vector<ExtraLayer> requirement_layers(const std::vector<engine::explore::Requirement>& requirements,
                                           const engine::explore::Explorer& explorer,
                                           const std::vector<core::Rgb>& colours) {
  std::vector<ExtraLayer> layers;
  const auto& features = explorer.scene().features;
  if (features.cols() == 0) return layers;
  for (std::size_t k = 0; k < requirements.size(); ++k) {
    layers.push_back({requirements[k].name, k < colours.size() ? colours[k] : core::Rgb{245, 130, 48},
                      requirements[k].model.evaluate(features).probability.cast<float>()});
  }
  return layers;
}

RvizMaps::RvizMaps(std::int64_t run, std::vector<engine::explore::Requirement> requirements)
    : run_(run), requirements_(std::move(requirements)), publisher_(std::make_unique<robot::ros::RosMapPublisher>()) {}

RvizMaps::~RvizMaps() = default;

std::unique_ptr<RvizMaps> rviz_maps_for(const RobotChoice& robot, std::int64_t run,
                                        const std::vector<engine::explore::Requirement>& requirements) {
  if (robot.kind != RobotChoice::Kind::ros) return nullptr;
  try {
    return std::make_unique<RvizMaps>(run, requirements);
  } catch (const Error& e) {
    spdlog::warn("run {}: no maps for RViz: {}", run, e.what());
    return nullptr;
  }
}

void RvizMaps::publish(const MapSource& maps) {
  for (MapStream stream : {MapStream::relevance, MapStream::choice, MapStream::affordances}) {
    if (maps.live() && !publisher_->watched(std::string(to_string(stream)))) continue;
    const MapSource::Points p = maps.points(stream);
    publisher_->publish_map(std::string(to_string(stream)), p.positions, p.colours, p.weights, maps.frame_id());
  }
  if (auto target = maps.target()) publisher_->publish_target(*target, maps.frame_id());
}

void RvizMaps::on_action(const core::Action& action, const engine::explore::Explorer& explorer) {
  if (auto maps = MapSource::capture(run_, explorer.iteration() + 1, explorer, action,
                                     requirement_layers(requirements_, explorer))) {
    publish(*maps);
  }
}

void RvizMaps::on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) {
  if (auto maps = MapSource::capture(run_, report.interaction.iteration, explorer, report.interaction.action,
                                     requirement_layers(requirements_, explorer))) {
    publish(*maps);
  }
}

}  // namespace affmap::server::live
