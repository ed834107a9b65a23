#pragma once
/// @file
/// A run's scene and maps as the dashboard draws them: captured once from the
/// explorer after a choice or a learning step, immutable, shared by every
/// subscriber, encoded on demand to the binary frame of docs/api.md ("Map
/// frames") — once per (stream, point budget), then cached.

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/core/action.h"
#include "engine/core/image.h"

namespace affmap::engine::explore {
class Explorer;
}

namespace affmap::server::live {

enum class MapStream : std::uint8_t { scene = 1, relevance = 2, choice = 3, affordances = 4 };
inline constexpr std::array<MapStream, 4> kMapStreams{MapStream::scene, MapStream::relevance,
                                                      MapStream::choice, MapStream::affordances};
std::string_view to_string(MapStream stream);
/// nullopt when the text names no map stream.
std::optional<MapStream> parse_map_stream(std::string_view text);

/// Size of the binary frame's header, bytes.
inline constexpr std::size_t kMapHeaderBytes = 64;
/// Bytes per point in a frame: xyz float32, rgba uint8, segment uint32, pixel uint32.
inline constexpr std::size_t kMapPointBytes = 24;

/// One more affordance drawn on the affordances map (a composite run's
/// requirement): its name, colour and relevance per supervoxel.
struct ExtraLayer {
  std::string name;
  core::Rgb colour;
  Eigen::VectorXf weights;
};

class MapSource {
 public:
  /// Captures the explorer's current scene and maps.
  /// @param iteration the interaction this scene is acted on in
  /// @param target the action chosen on this scene, if any
  /// @param extra the requirements' layers for the affordances map (their
  ///        weights one per supervoxel of the scene)
  /// @return nullptr when the explorer holds no scene
  static std::shared_ptr<const MapSource> capture(std::int64_t run, std::int64_t iteration,
                                                  const engine::explore::Explorer& explorer,
                                                  const std::optional<core::Action>& target,
                                                  const std::vector<ExtraLayer>& extra);

  std::int64_t run() const { return run_; }
  std::int64_t iteration() const { return iteration_; }
  /// Valid points of the scene (before decimation).
  std::size_t size() const { return positions_.size() / 3; }

  /// The binary frame of one stream with at most max_points points (every
  /// k-th point, k the smallest stride that fits). Cached per (stream,
  /// max_points): the same string is shared by every subscriber.
  /// @param max_points ≥ 1
  std::shared_ptr<const std::string> frame(MapStream stream, std::size_t max_points) const;

  /// One stream at full resolution as plain arrays (for RViz): positions,
  /// colours and weights in [0, 1].
  struct Points {
    std::vector<Eigen::Vector3f> positions;
    std::vector<core::Rgb> colours;
    std::vector<float> weights;
  };
  Points points(MapStream stream) const;
  /// The frame of the positions (the cloud's frame_id).
  const std::string& frame_id() const { return frame_id_; }
  /// The chosen target, if any.
  std::optional<Eigen::Vector3f> target() const {
    if (target_segment_ < 0) return std::nullopt;
    return target_point_;
  }

  /// The same content as JSON (the API's format=json).
  nlohmann::json to_json(MapStream stream, std::size_t max_points) const;

 private:
  struct PointColour {
    std::uint8_t r, g, b, w;
  };
  PointColour colour(MapStream stream, std::size_t point) const;
  std::size_t stride(std::size_t max_points) const;

  std::int64_t run_ = 0, iteration_ = 0;
  std::uint32_t width_ = 0, height_ = 0;
  std::int32_t target_segment_ = -1;
  std::string frame_id_;
  /// Low 32 bits of the Unix time in ms at capture (latency measurements).
  std::uint32_t published_ms_ = 0;
  Eigen::Vector3f target_point_;
  std::vector<float> positions_;  // 3 per point
  std::vector<std::uint8_t> rgb_;  // 3 per point
  std::vector<std::uint32_t> segment_, pixel_;
  // Per supervoxel.
  std::vector<float> relevance_, choice_;
  float choice_max_ = 0;
  std::vector<core::Rgb> affordance_colour_;
  std::vector<float> affordance_weight_;

  mutable std::mutex cache_mutex_;  // guards cache_ (every subscriber encodes from the same frame)
  mutable std::map<std::pair<MapStream, std::size_t>, std::shared_ptr<const std::string>> cache_;
};

}  // namespace affmap::server::live
