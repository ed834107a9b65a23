#pragma once
/// @file
/// A run's maps for RViz: while a run drives the robot over ROS, its
/// relevance, choice and affordances maps go out as PointCloud2 (RGB and
/// intensity = weight) on /affmap/<map> and the chosen target as a
/// PointStamped on /affmap/target, as the dashboard shows them.

#include <memory>

#include "server/live/map_frame.h"
#include "server/run/robot_factory.h"
#include "server/run/run.h"

namespace affmap::robot::ros {
class RosMapPublisher;
}

namespace affmap::server::live {

class RvizMaps final : public RunListener {
 public:
  /// @param extra the requirements' layers, as the dashboard's affordances map
  /// @throw affmap::Error when the ROS master does not answer
  RvizMaps(std::int64_t run, std::vector<engine::explore::Requirement> requirements);
  ~RvizMaps() override;

  void on_action(const core::Action& action, const engine::explore::Explorer& explorer) override;
  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;
  /// Publishes maps captured elsewhere (the run manager captures once for
  /// both). A live map's stream that nobody subscribes to is not converted
  /// (the next live map comes soon); the others always are, so that a late
  /// subscriber gets the run's maps from the latched topic.
  void publish(const MapSource& maps);

 private:
  std::int64_t run_;
  std::vector<engine::explore::Requirement> requirements_;
  std::unique_ptr<robot::ros::RosMapPublisher> publisher_;
};

/// RViz's maps for a run that drives a robot over ROS; null for any other
/// robot, and (with a warning) when the ROS master does not answer.
std::unique_ptr<RvizMaps> rviz_maps_for(const RobotChoice& robot, std::int64_t run,
                                        const std::vector<engine::explore::Requirement>& requirements);

/// The requirements' layers of an explorer's current scene, in the colours
/// given (orange for those without one).
std::vector<ExtraLayer> requirement_layers(const std::vector<engine::explore::Requirement>& requirements,
                                           const engine::explore::Explorer& explorer,
                                           const std::vector<core::Rgb>& colours = {});

}  // namespace affmap::server::live
