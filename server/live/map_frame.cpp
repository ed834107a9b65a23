#include "server/live/map_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

#include "engine/explore/explorer.h"
#include "engine/perception/affordances_map.h"
#include "engine/perception/display.h"

namespace affmap::server::live {
namespace {

constexpr std::uint32_t kNoSegment = 0xFFFFFFFFu;

template <typename T>
void put(std::string& out, std::size_t offset, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::memcpy(out.data() + offset, &value, sizeof(T));  // the host is little-endian (x86-64, arm64)
}

}  // namespace

std::string_view to_string(MapStream stream) {
  switch (stream) {
    case MapStream::scene: return "scene";
    case MapStream::relevance: return "relevance";
    case MapStream::choice: return "choice";
    case MapStream::affordances: return "affordances";
  }
  return "?";
}

std::optional<MapStream> parse_map_stream(std::string_view text) {
  for (MapStream s : kMapStreams) {
    if (to_string(s) == text) return s;
  }
  return std::nullopt;
}

std::shared_ptr<const MapSource> MapSource::capture(std::int64_t run, std::int64_t iteration,
                                                    const engine::explore::Explorer& explorer,
                                                    const std::optional<core::Action>& target,
                                                    const std::vector<ExtraLayer>& extra) {
  const engine::explore::Scene& scene = explorer.scene();
  const core::Cloud& cloud = scene.observation.cloud;
  if (cloud.empty()) return nullptr;
  auto source = std::make_shared<MapSource>();
  MapSource& m = *source;
  m.run_ = run;
  m.iteration_ = iteration;
  m.frame_id_ = cloud.frame_id;
  m.width_ = cloud.organised() ? cloud.width : 0;
  m.height_ = cloud.organised() ? cloud.height : 0;
  const std::size_t segments = scene.size();
  std::vector<std::uint32_t> point_segment(cloud.size(), kNoSegment);
  for (const core::Segment& s : scene.segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      if (i < point_segment.size()) point_segment[i] = s.id;
    }
  }
  const std::size_t valid = cloud.valid_count();
  m.positions_.reserve(3 * valid);
  m.rgb_.reserve(3 * valid);
  m.segment_.reserve(valid);
  m.pixel_.reserve(valid);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    m.positions_.insert(m.positions_.end(), {p.x, p.y, p.z});
    m.rgb_.insert(m.rgb_.end(), {p.r, p.g, p.b});
    m.segment_.push_back(point_segment[i]);
    m.pixel_.push_back(static_cast<std::uint32_t>(i));
  }

  const Eigen::VectorXd& relevance = explorer.relevance();
  const Eigen::VectorXd choice = explorer.choice_distribution();
  m.relevance_.assign(segments, 0.0f);
  m.choice_.assign(segments, 0.0f);
  for (std::size_t k = 0; k < segments; ++k) {
    if (k < static_cast<std::size_t>(relevance.size())) m.relevance_[k] = static_cast<float>(relevance[k]);
    if (k < static_cast<std::size_t>(choice.size())) m.choice_[k] = static_cast<float>(choice[k]);
  }
  m.choice_max_ = m.choice_.empty() ? 0.0f : *std::max_element(m.choice_.begin(), m.choice_.end());

  m.affordance_colour_.assign(segments, core::Rgb{96, 96, 96});
  m.affordance_weight_.assign(segments, 0.0f);
  if (segments > 0) {
    std::vector<engine::perception::AffordanceLayer> layers;
    for (const ExtraLayer& e : extra) {
      if (static_cast<std::size_t>(e.weights.size()) == segments) {
        layers.push_back({e.name, e.weights.cwiseMax(0.0f).cwiseMin(1.0f), e.colour});
      }
    }
    layers.push_back({explorer.spec().name,
                      Eigen::Map<const Eigen::VectorXf>(m.relevance_.data(), segments)
                          .cwiseMax(0.0f)
                          .cwiseMin(1.0f),
                      explorer.spec().colour});
    const engine::perception::AffordancesMap map =
        engine::perception::merge(layers, engine::perception::AffordancesMapOptions{});
    for (std::size_t k = 0; k < segments; ++k) {
      m.affordance_colour_[k] = map.colours[k];
      m.affordance_weight_[k] = map.weights.col(static_cast<Eigen::Index>(k)).maxCoeff();
    }
  }

  if (target) {
    m.target_segment_ = static_cast<std::int32_t>(target->segment_id);
    m.target_point_ = target->target;
  } else {
    m.target_point_.setConstant(std::numeric_limits<float>::quiet_NaN());
  }
  // Captured: from now on the map is on its way to the subscribers.
  m.published_ms_ = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count() &
      0xFFFFFFFFu);
  return source;
}

MapSource::PointColour MapSource::colour(MapStream stream, std::size_t i) const {
  const std::uint32_t s = segment_[i];
  auto weight_byte = [](float w) {
    return static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(w, 0.0f, 1.0f)));
  };
  if (stream == MapStream::scene) return {rgb_[3 * i], rgb_[3 * i + 1], rgb_[3 * i + 2], 255};
  if (s == kNoSegment || s >= relevance_.size()) {
    // Outside every supervoxel: the camera's colour, dimmed, weight 0.
    return {static_cast<std::uint8_t>(rgb_[3 * i] / 3), static_cast<std::uint8_t>(rgb_[3 * i + 1] / 3),
            static_cast<std::uint8_t>(rgb_[3 * i + 2] / 3), 0};
  }
  float w = 0;
  core::Rgb c;
  switch (stream) {
    case MapStream::relevance:
      w = relevance_[s];
      c = engine::perception::weight_colour(w);
      break;
    case MapStream::choice:
      w = choice_max_ > 0 ? choice_[s] / choice_max_ : 0.0f;
      c = engine::perception::weight_colour(w);
      break;
    default:
      w = affordance_weight_[s];
      c = affordance_colour_[s];
      break;
  }
  return {c.r, c.g, c.b, weight_byte(w)};
}

std::size_t MapSource::stride(std::size_t max_points) const {
  const std::size_t n = size();
  max_points = std::max<std::size_t>(max_points, 1);
  return n <= max_points ? 1 : (n + max_points - 1) / max_points;
}

std::shared_ptr<const std::string> MapSource::frame(MapStream stream, std::size_t max_points) const {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find({stream, max_points});
    if (it != cache_.end()) return it->second;
  }
  const std::size_t k = stride(max_points);
  const std::size_t total = size();
  const std::size_t n = (total + k - 1) / k;
  auto out = std::make_shared<std::string>(kMapHeaderBytes + kMapPointBytes * n, '\0');
  std::string& f = *out;
  std::memcpy(f.data(), "AFM1", 4);
  put<std::uint8_t>(f, 4, static_cast<std::uint8_t>(stream));
  put<std::uint8_t>(f, 5, k > 1 ? 1 : 0);
  put<std::uint16_t>(f, 6, static_cast<std::uint16_t>(kMapHeaderBytes));
  put<std::int64_t>(f, 8, run_);
  put<std::int64_t>(f, 16, iteration_);
  put<std::uint32_t>(f, 24, static_cast<std::uint32_t>(n));
  put<std::uint32_t>(f, 28, static_cast<std::uint32_t>(total));
  put<std::uint32_t>(f, 32, width_);
  put<std::uint32_t>(f, 36, height_);
  put<std::int32_t>(f, 40, target_segment_);
  put<float>(f, 44, target_point_.x());
  put<float>(f, 48, target_point_.y());
  put<float>(f, 52, target_point_.z());
  put<float>(f, 56, stream == MapStream::choice ? choice_max_ : 1.0f);
  put<std::uint32_t>(f, 60, published_ms_);
  char* positions = f.data() + kMapHeaderBytes;
  char* colours = positions + 12 * n;
  char* segments = colours + 4 * n;
  char* pixels = segments + 4 * n;
  for (std::size_t j = 0, i = 0; j < n; ++j, i += k) {
    std::memcpy(positions + 12 * j, &positions_[3 * i], 12);
    const PointColour c = colour(stream, i);
    const std::uint8_t rgbw[4] = {c.r, c.g, c.b, c.w};
    std::memcpy(colours + 4 * j, rgbw, 4);
    std::memcpy(segments + 4 * j, &segment_[i], 4);
    std::memcpy(pixels + 4 * j, &pixel_[i], 4);
  }
  std::shared_ptr<const std::string> frame = std::move(out);
  std::lock_guard<std::mutex> lock(cache_mutex_);
  return cache_.emplace(std::make_pair(stream, max_points), frame).first->second;
}

MapSource::Points MapSource::points(MapStream stream) const {
  Points out;
  out.positions.reserve(size());
  out.colours.reserve(size());
  out.weights.reserve(size());
  for (std::size_t i = 0; i < size(); ++i) {
    const PointColour c = colour(stream, i);
    out.positions.emplace_back(positions_[3 * i], positions_[3 * i + 1], positions_[3 * i + 2]);
    out.colours.push_back({c.r, c.g, c.b});
    out.weights.push_back(c.w / 255.0f);
  }
  return out;
}

nlohmann::json MapSource::to_json(MapStream stream, std::size_t max_points) const {
  const std::size_t k = stride(max_points);
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < size(); i += k) {
    const PointColour c = colour(stream, i);
    const std::uint32_t s = segment_[i];
    points.push_back({positions_[3 * i], positions_[3 * i + 1], positions_[3 * i + 2], c.r, c.g, c.b,
                      c.w, s == kNoSegment ? nlohmann::json() : nlohmann::json(s)});
  }
  nlohmann::json target = nullptr;
  if (target_segment_ >= 0) {
    target = {{"segment", target_segment_},
              {"point", {target_point_.x(), target_point_.y(), target_point_.z()}}};
  }
  return {{"run", run_},
          {"iteration", iteration_},
          {"stream", to_string(stream)},
          {"total_points", size()},
          {"width", width_},
          {"height", height_},
          {"max_value", stream == MapStream::choice ? choice_max_ : 1.0f},
          {"published_ms", published_ms_},
          {"target", target},
          {"points", std::move(points)}};
}

}  // namespace affmap::server::live
