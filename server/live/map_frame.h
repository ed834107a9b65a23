#pragma once
/// @file
/// A run's scene and maps as the dashboard draws them (docs/api.md, "Map
/// frames", protocol 2). The geometry of an observed cloud (MapScene) is
/// captured once and shared by every capture of that cloud; the maps
/// (MapSource: relevance, choice, affordances) are values per supervoxel
/// that refer to it by its id. Both are immutable once captured, shared by
/// every subscriber, and encoded on demand, then cached: a scene frame once
/// per point budget, a value frame once per stream.

#include <array>
#include <cmath>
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
struct Scene;
}

namespace affmap::server::live {

enum class MapStream : std::uint8_t { scene = 1, relevance = 2, choice = 3, affordances = 4 };
inline constexpr std::array<MapStream, 4> kMapStreams{MapStream::scene, MapStream::relevance,
                                                      MapStream::choice, MapStream::affordances};
std::string_view to_string(MapStream stream);
/// nullopt when the text names no map stream.
std::optional<MapStream> parse_map_stream(std::string_view text);

/// The version of the map frames (the `hello` message's `map_protocol`).
inline constexpr int kMapProtocol = 2;
/// Header sizes of the two kinds of frame, bytes.
inline constexpr std::size_t kSceneHeaderBytes = 80;
inline constexpr std::size_t kValueHeaderBytes = 64;
/// Bytes per supervoxel in a value frame: rgbw uint8 ×4, value float32.
inline constexpr std::size_t kValueBytes = 8;
/// Supervoxel id of a point in no supervoxel.
inline constexpr std::uint32_t kNoSegment = 0xFFFFFFFFu;

/// Flags of a scene frame (byte 5).
inline constexpr std::uint8_t kSceneDecimated = 1;     ///< every k-th point
inline constexpr std::uint8_t kSceneSegments16 = 2;    ///< supervoxel ids uint16 (0xFFFF: none)
inline constexpr std::uint8_t kScenePixelBitmap = 4;   ///< the points' pixels as a bitmap

/// Flags of a value frame (byte 5).
inline constexpr std::uint8_t kValuesLive = 1;  ///< a view scored between actions, not acted on

/// The layout of a scene frame of n points: positions uint16 ×3 at the
/// header's end, colours uint8 ×3, then (from a multiple of 4) the
/// supervoxel ids, uint16 or uint32 each, then (from a multiple of 4) for an
/// organised cloud a bitmap of its width × height pixels, bit set where a
/// point of the frame is (the points are in pixel order).
struct SceneLayout {
  std::size_t colours = 0, segments = 0, pixels = 0, bytes = 0;
};
SceneLayout scene_layout(std::size_t n, std::size_t segment_bytes, std::size_t pixels);

/// The scene id a frame refers to (both kinds: bytes 24–31).
/// @return nullopt when `frame` is shorter than a header
std::optional<std::uint64_t> frame_scene_id(const std::string& frame);

/// One more affordance drawn on the affordances map (a composite run's
/// requirement): its name, colour and relevance per supervoxel.
struct ExtraLayer {
  std::string name;
  core::Rgb colour;
  Eigen::VectorXf weights;
};

/// A scene and its maps, scored by an explorer or apart from it (a live
/// view: engine::explore::Scoring). The vectors have one value per
/// supervoxel of the scene.
struct ScoredScene {
  const engine::explore::Scene& scene;
  const Eigen::VectorXd& relevance;
  const Eigen::VectorXd& choice;
  std::string affordance;
  core::Rgb colour;
  /// A view scored between actions (value frames flag it), not the scene acted on.
  bool live = false;
};

/// The valid points of one observed cloud: where they are, their camera
/// colour, their supervoxel and pixel. Its id is a 64-bit hash of all of it,
/// so the same cloud segmented the same way has the same id (in this server
/// and the next).
class MapScene {
 public:
  std::uint64_t id() const { return id_; }
  std::int64_t run() const { return run_; }
  /// Valid points (before decimation).
  std::size_t size() const { return segment_.size(); }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  /// The frame of the positions (the cloud's frame_id).
  const std::string& frame_id() const { return frame_id_; }

  /// The scene frame with at most max_points points (every k-th point, k the
  /// smallest stride that fits). Cached per stride (budgets that keep the
  /// same points share the frame).
  /// @param max_points ≥ 1
  std::shared_ptr<const std::string> frame(std::size_t max_points) const;
  /// The same content as JSON (exact positions, not quantised).
  nlohmann::json to_json(std::size_t max_points) const;

 private:
  friend class MapSource;
  std::size_t stride(std::size_t max_points) const;
  bool same_points(const MapScene& other) const;

  std::uint64_t id_ = 0;
  std::int64_t run_ = 0, iteration_ = 0;
  std::uint32_t width_ = 0, height_ = 0;
  std::string frame_id_;
  std::uint32_t published_ms_ = 0;
  std::vector<float> positions_;
  std::vector<std::uint8_t> rgb_;
  std::vector<std::uint32_t> segment_, pixel_;

  mutable std::mutex cache_mutex_;  // guards cache_ (subscribers encode from any thread)
  mutable std::map<std::size_t, std::shared_ptr<const std::string>> cache_;  // by stride
};

/// The maps of one capture: per supervoxel of its scene, the relevance,
/// the choice probability and the affordances' colour and weight, and the
/// chosen target.
class MapSource {
 public:
  /// Captures the explorer's current scene and maps.
  /// @param iteration the interaction this scene is acted on in
  /// @param target the action chosen on this scene, if any
  /// @param extra the requirements' layers for the affordances map (their
  ///        weights one per supervoxel of the scene)
  /// @param previous the run's capture before this one, if any: its scene is
  ///        shared when the explorer still holds the same one, and this
  ///        capture's sequence number follows its
  /// @return nullptr when the explorer holds no scene
  static std::shared_ptr<const MapSource> capture(std::int64_t run, std::int64_t iteration,
                                                  const engine::explore::Explorer& explorer,
                                                  const std::optional<core::Action>& target,
                                                  const std::vector<ExtraLayer>& extra,
                                                  const MapSource* previous = nullptr);

  /// Captures a scene scored elsewhere.
  /// @param target where the robot acts (or is about to), if anywhere
  /// @param target_segment its supervoxel in this scene, -1 for none (a live
  ///        view's supervoxels are not the scene's acted on)
  /// @return nullptr when the scene has no points
  static std::shared_ptr<const MapSource> capture(std::int64_t run, std::int64_t iteration,
                                                  const ScoredScene& scored,
                                                  const std::optional<Eigen::Vector3f>& target,
                                                  std::int32_t target_segment,
                                                  const std::vector<ExtraLayer>& extra,
                                                  const MapSource* previous = nullptr);

  std::int64_t run() const { return run_; }
  std::int64_t iteration() const { return iteration_; }
  /// A view scored between actions (the live relevance map).
  bool live() const { return live_; }
  /// This run's captures are numbered from 1 in the server's life: a client
  /// that sees a gap in a stream skipped maps.
  std::uint32_t sequence() const { return sequence_; }
  const MapScene& scene() const { return *scene_; }
  std::uint64_t scene_id() const { return scene_->id(); }
  /// Supervoxels the values are given for.
  std::size_t supervoxels() const { return relevance_.size(); }

  /// The scene frame of this capture's scene (MapScene::frame).
  std::shared_ptr<const std::string> scene_frame(std::size_t max_points) const {
    return scene_->frame(max_points);
  }
  /// The value frame of one stream (the scene stream's carries the target
  /// and no values). Cached: the same string is shared by every subscriber.
  std::shared_ptr<const std::string> frame(MapStream stream) const;
  /// A value frame as JSON (the API's format=json).
  nlohmann::json to_json(MapStream stream) const;

  /// One stream at full resolution as plain arrays, one entry per point (for
  /// RViz): positions, colours and weights in [0, 1].
  struct Points {
    std::vector<Eigen::Vector3f> positions;
    std::vector<core::Rgb> colours;
    std::vector<float> weights;
  };
  Points points(MapStream stream) const;
  const std::string& frame_id() const { return scene_->frame_id(); }
  /// The chosen target, if any.
  std::optional<Eigen::Vector3f> target() const {
    if (std::isnan(target_point_.x())) return std::nullopt;
    return target_point_;
  }

 private:
  struct Rgbw {
    std::uint8_t r, g, b, w;
  };
  /// Colour and weight of supervoxel s in a value stream.
  Rgbw supervoxel_colour(MapStream stream, std::size_t s) const;
  /// Colour and weight of point i (its supervoxel's, or its camera colour
  /// dimmed with weight 0 when it is in none): what a client draws.
  Rgbw point_colour(MapStream stream, std::size_t i) const;
  float value(MapStream stream, std::size_t s) const;

  std::int64_t run_ = 0, iteration_ = 0;
  std::uint32_t sequence_ = 1;
  bool live_ = false;
  std::shared_ptr<const MapScene> scene_;
  std::int32_t target_segment_ = -1;
  /// Low 32 bits of the Unix time in ms at capture (latency measurements).
  std::uint32_t published_ms_ = 0;
  Eigen::Vector3f target_point_;
  std::vector<float> relevance_, choice_;
  float choice_max_ = 0;
  std::vector<core::Rgb> affordance_colour_;
  std::vector<float> affordance_weight_;

  mutable std::mutex cache_mutex_;  // guards cache_ (every subscriber encodes from the same capture)
  mutable std::map<MapStream, std::shared_ptr<const std::string>> cache_;
};

}  // namespace affmap::server::live
