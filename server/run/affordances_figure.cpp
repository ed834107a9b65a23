#include "server/run/affordances_figure.h"

#include <algorithm>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/cmm/model.h"
#include "engine/core/error.h"
#include "engine/explore/experiment_config.h"
#include "engine/explore/perception_pipeline.h"
#include "engine/perception/affordances_map.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/display.h"
#include "server/run/robot_factory.h"

namespace affmap::server {
namespace {

namespace perception = engine::perception;

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

// The top view with one colour swatch and name per affordance, top left.
void write_with_legend(const std::string& path, const core::Image& image,
                       const std::vector<perception::AffordanceLayer>& layers) {
  cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  int y = 12;
  for (const auto& layer : layers) {
    const cv::Scalar colour(layer.colour.b, layer.colour.g, layer.colour.r);
    cv::rectangle(bgr, cv::Rect(10, y, 18, 18), colour, cv::FILLED);
    cv::putText(bgr, layer.name, cv::Point(36, y + 15), cv::FONT_HERSHEY_SIMPLEX, 0.55,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    y += 26;
  }
  if (!cv::imwrite(path, bgr)) throw Error(path + ": cannot write the PNG");
}

}  // namespace

void write_affordances_figure(const std::string& dir, const std::string& scene_config,
                              const std::vector<FigureLayer>& layers, std::uint64_t seed) {
  if (layers.empty()) return;
  write_affordances_figure(dir, engine::explore::load_experiment(scene_config), layers, seed);
}

void write_affordances_figure(const std::string& dir, const engine::explore::ExperimentConfig& config,
                              const std::vector<FigureLayer>& layers, std::uint64_t seed) {
  if (layers.empty()) return;
  BuiltRobot robot = build_robot(RobotChoice{}, config.robot, config.affordance.name, seed);
  core::Observation observation = robot.robot->observe();
  observation.cloud.labels.clear();
  const engine::explore::Scene scene = engine::explore::make_describer(config.perception)(observation);

  std::map<std::string, Eigen::VectorXd> own;  // each model's P(affordance | x)
  std::vector<perception::AffordanceLayer> merged;
  for (const FigureLayer& layer : layers) {
    const nlohmann::json record = read_json(layer.run_json);
    if (!record.contains("config") || !record.contains("model")) {
      throw Error(layer.run_json + ": not a run.json (no config or model)");
    }
    const auto run_config = engine::explore::experiment_from_json(record["config"]);
    const auto model = engine::cmm::Model::from_json(record["model"]);
    Eigen::VectorXd weights = model.evaluate(scene.features).probability;
    own[layer.name] = weights;
    for (const std::string& required : run_config.affordance.requires_) {
      if (own.count(required)) weights = weights.cwiseProduct(own[required]);
    }
    merged.push_back({layer.name, weights.cast<float>(), run_config.affordance.colour});
  }
  const perception::AffordancesMap map = perception::merge(merged, perception::AffordancesMapOptions{});
  const core::Cloud coloured = perception::colour_by_map(scene.observation.cloud, scene.segmentation, map);
  perception::save_cloud(dir + "/affordances.ply", coloured);
  write_with_legend(dir + "/affordances.png", perception::top_view(coloured), merged);
}

}  // namespace affmap::server
