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

template <typename T>
void put(std::string& out, std::size_t offset, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  std::memcpy(out.data() + offset, &value, sizeof(T));  // the host is little-endian (x86-64, arm64)
}

std::uint32_t now_ms32() {
  return static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count() &
      0xFFFFFFFFu);
}

/// A 64-bit hash of bytes, eight at a time (not cryptographic: it tells
/// scenes apart, nobody forges them).
class Hash {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, p + i, 8);
      mix(word);
    }
    std::uint64_t tail = 0;
    std::memcpy(&tail, p + i, bytes - i);
    mix(tail ^ (static_cast<std::uint64_t>(bytes) << 56));
  }
  std::uint64_t value() const {
    std::uint64_t h = h_;
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    return h;
  }

 private:
  void mix(std::uint64_t word) {
    h_ = (h_ ^ word) * 0x9E3779B97F4A7C15ull;
    h_ ^= h_ >> 29;
  }
  std::uint64_t h_ = 0x243F6A8885A308D3ull;
};

std::uint8_t weight_byte(float w) { return static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(w, 0.0f, 1.0f))); }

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

SceneLayout scene_layout(std::size_t n, std::size_t segment_bytes, std::size_t pixels) {
  auto align4 = [](std::size_t x) { return (x + 3) / 4 * 4; };
  SceneLayout l;
  l.colours = kSceneHeaderBytes + 6 * n;
  l.segments = align4(l.colours + 3 * n);
  l.pixels = align4(l.segments + segment_bytes * n);
  l.bytes = l.pixels + (pixels + 7) / 8;
  return l;
}

std::optional<std::uint64_t> frame_scene_id(const std::string& frame) {
  if (frame.size() < kValueHeaderBytes) return std::nullopt;
  std::uint64_t id;
  std::memcpy(&id, frame.data() + 24, 8);
  return id;
}

// ---------------------------------------------------------------- MapScene

std::size_t MapScene::stride(std::size_t max_points) const {
  const std::size_t n = size();
  max_points = std::max<std::size_t>(max_points, 1);
  return n <= max_points ? 1 : (n + max_points - 1) / max_points;
}

bool MapScene::same_points(const MapScene& other) const {
  return width_ == other.width_ && height_ == other.height_ && frame_id_ == other.frame_id_ &&
         segment_ == other.segment_ && pixel_ == other.pixel_ && rgb_ == other.rgb_ &&
         positions_.size() == other.positions_.size() &&
         std::memcmp(positions_.data(), other.positions_.data(), positions_.size() * sizeof(float)) == 0;
}

std::shared_ptr<const std::string> MapScene::frame(std::size_t max_points) const {
  // Cached by stride: every budget that keeps the same points shares a frame.
  const std::size_t k = stride(max_points);
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(k);
    if (it != cache_.end()) return it->second;
  }
  const std::size_t total = size();
  const std::size_t n = (total + k - 1) / k;
  // Quantised positions: origin + q · scale per axis, q in [0, 65535] over
  // the points' bounding box (the error is at most half a step).
  std::array<float, 3> origin{0, 0, 0}, scale{0, 0, 0};
  if (n > 0) {
    std::array<float, 3> lo, hi;
    lo.fill(std::numeric_limits<float>::max());
    hi.fill(std::numeric_limits<float>::lowest());
    for (std::size_t i = 0; i < total; i += k) {
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], positions_[3 * i + a]);
        hi[a] = std::max(hi[a], positions_[3 * i + a]);
      }
    }
    for (int a = 0; a < 3; ++a) {
      origin[a] = lo[a];
      scale[a] = (hi[a] - lo[a]) / 65535.0f;
    }
  }
  // Supervoxel ids in 16 bits when they fit; pixels as a bitmap of the
  // image (the points are in pixel order), none for an unorganised cloud.
  const bool narrow = std::all_of(segment_.begin(), segment_.end(),
                                  [](std::uint32_t s) { return s == kNoSegment || s < 0xFFFFu; });
  const std::size_t image = static_cast<std::size_t>(width_) * height_;
  const SceneLayout layout = scene_layout(n, narrow ? 2 : 4, image);
  auto out = std::make_shared<std::string>(layout.bytes, '\0');
  std::string& f = *out;
  std::memcpy(f.data(), "AFS2", 4);
  put<std::uint8_t>(f, 4, static_cast<std::uint8_t>(MapStream::scene));
  put<std::uint8_t>(f, 5, static_cast<std::uint8_t>((k > 1 ? kSceneDecimated : 0) | (narrow ? kSceneSegments16 : 0) |
                                                    (image > 0 ? kScenePixelBitmap : 0)));
  put<std::uint16_t>(f, 6, static_cast<std::uint16_t>(kSceneHeaderBytes));
  put<std::int64_t>(f, 8, run_);
  put<std::int64_t>(f, 16, iteration_);
  put<std::uint64_t>(f, 24, id_);
  put<std::uint32_t>(f, 32, static_cast<std::uint32_t>(n));
  put<std::uint32_t>(f, 36, published_ms_);
  put<std::uint32_t>(f, 40, static_cast<std::uint32_t>(total));
  put<std::uint32_t>(f, 44, width_);
  put<std::uint32_t>(f, 48, height_);
  put<std::uint32_t>(f, 52, static_cast<std::uint32_t>(k));
  for (int a = 0; a < 3; ++a) {
    put<float>(f, 56 + 4 * a, origin[a]);
    put<float>(f, 68 + 4 * a, scale[a]);
  }
  char* positions = f.data() + kSceneHeaderBytes;
  char* colours = f.data() + layout.colours;
  char* segments = f.data() + layout.segments;
  auto* bitmap = reinterpret_cast<unsigned char*>(f.data() + layout.pixels);
  for (std::size_t j = 0, i = 0; j < n; ++j, i += k) {
    for (int a = 0; a < 3; ++a) {
      const float q = scale[a] > 0 ? (positions_[3 * i + a] - origin[a]) / scale[a] : 0.0f;
      const auto v = static_cast<std::uint16_t>(std::clamp<long>(std::lround(q), 0, 65535));
      std::memcpy(positions + 6 * j + 2 * a, &v, 2);
    }
    std::memcpy(colours + 3 * j, &rgb_[3 * i], 3);
    if (narrow) {
      const auto s = static_cast<std::uint16_t>(segment_[i] == kNoSegment ? 0xFFFFu : segment_[i]);
      std::memcpy(segments + 2 * j, &s, 2);
    } else {
      std::memcpy(segments + 4 * j, &segment_[i], 4);
    }
    if (image > 0 && pixel_[i] < image) bitmap[pixel_[i] / 8] |= static_cast<unsigned char>(1u << (pixel_[i] % 8));
  }
  std::shared_ptr<const std::string> frame = std::move(out);
  std::lock_guard<std::mutex> lock(cache_mutex_);
  return cache_.emplace(k, frame).first->second;
}

nlohmann::json MapScene::to_json(std::size_t max_points) const {
  const std::size_t k = stride(max_points);
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t i = 0; i < size(); i += k) {
    const std::uint32_t s = segment_[i];
    points.push_back({positions_[3 * i], positions_[3 * i + 1], positions_[3 * i + 2], rgb_[3 * i], rgb_[3 * i + 1],
                      rgb_[3 * i + 2], s == kNoSegment ? nlohmann::json() : nlohmann::json(s), pixel_[i]});
  }
  return {{"run", run_},
          {"iteration", iteration_},
          {"scene", std::to_string(id_)},
          {"total_points", size()},
          {"width", width_},
          {"height", height_},
          {"stride", k},
          {"frame_id", frame_id_},
          {"points", std::move(points)}};
}

// --------------------------------------------------------------- MapSource

std::shared_ptr<const MapSource> MapSource::capture(std::int64_t run, std::int64_t iteration,
                                                    const engine::explore::Explorer& explorer,
                                                    const std::optional<core::Action>& target,
                                                    const std::vector<ExtraLayer>& extra,
                                                    const MapSource* previous) {
  ScoredScene scored{explorer.scene(), explorer.relevance(), explorer.choice_distribution(), explorer.spec().name,
                     explorer.spec().colour, false};
  return capture(run, iteration, scored, target ? std::optional<Eigen::Vector3f>(target->target) : std::nullopt,
                 target ? static_cast<std::int32_t>(target->segment_id) : -1, extra, previous);
}

std::shared_ptr<const MapSource> MapSource::capture(std::int64_t run, std::int64_t iteration,
                                                    const ScoredScene& scored,
                                                    const std::optional<Eigen::Vector3f>& target,
                                                    std::int32_t target_segment,
                                                    const std::vector<ExtraLayer>& extra,
                                                    const MapSource* previous) {
  const engine::explore::Scene& scene = scored.scene;
  const core::Cloud& cloud = scene.observation.cloud;
  if (cloud.empty()) return nullptr;
  auto source = std::make_shared<MapSource>();
  MapSource& m = *source;
  m.run_ = run;
  m.iteration_ = iteration;
  m.sequence_ = previous ? previous->sequence_ + 1 : 1;
  m.live_ = scored.live;

  auto geometry = std::make_shared<MapScene>();
  MapScene& g = *geometry;
  g.run_ = run;
  g.iteration_ = iteration;
  g.frame_id_ = cloud.frame_id;
  g.width_ = cloud.organised() ? cloud.width : 0;
  g.height_ = cloud.organised() ? cloud.height : 0;
  const std::size_t segments = scene.size();
  std::vector<std::uint32_t> point_segment(cloud.size(), kNoSegment);
  for (const core::Segment& s : scene.segmentation.segments) {
    for (std::uint32_t i : s.point_indices) {
      if (i < point_segment.size()) point_segment[i] = s.id;
    }
  }
  const std::size_t valid = cloud.valid_count();
  g.positions_.reserve(3 * valid);
  g.rgb_.reserve(3 * valid);
  g.segment_.reserve(valid);
  g.pixel_.reserve(valid);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    g.positions_.insert(g.positions_.end(), {p.x, p.y, p.z});
    g.rgb_.insert(g.rgb_.end(), {p.r, p.g, p.b});
    g.segment_.push_back(point_segment[i]);
    g.pixel_.push_back(static_cast<std::uint32_t>(i));
  }
  if (previous && previous->scene_->same_points(g)) {
    m.scene_ = previous->scene_;  // the same cloud: its frames are already encoded
  } else {
    Hash h;
    const std::uint32_t dims[2] = {g.width_, g.height_};
    h.add(dims, sizeof dims);
    h.add(g.frame_id_.data(), g.frame_id_.size());
    h.add(g.positions_.data(), g.positions_.size() * sizeof(float));
    h.add(g.rgb_.data(), g.rgb_.size());
    h.add(g.segment_.data(), g.segment_.size() * sizeof(std::uint32_t));
    h.add(g.pixel_.data(), g.pixel_.size() * sizeof(std::uint32_t));
    g.id_ = h.value();
    g.published_ms_ = now_ms32();
    m.scene_ = std::move(geometry);
  }

  const Eigen::VectorXd& relevance = scored.relevance;
  const Eigen::VectorXd& choice = scored.choice;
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
    layers.push_back({scored.affordance,
                      Eigen::Map<const Eigen::VectorXf>(m.relevance_.data(), segments)
                          .cwiseMax(0.0f)
                          .cwiseMin(1.0f),
                      scored.colour});
    const engine::perception::AffordancesMap map =
        engine::perception::merge(layers, engine::perception::AffordancesMapOptions{});
    for (std::size_t k = 0; k < segments; ++k) {
      m.affordance_colour_[k] = map.colours[k];
      m.affordance_weight_[k] = map.weights.col(static_cast<Eigen::Index>(k)).maxCoeff();
    }
  }

  if (target) {
    m.target_segment_ = target_segment;
    m.target_point_ = *target;
  } else {
    m.target_point_.setConstant(std::numeric_limits<float>::quiet_NaN());
  }
  // Captured: from now on the map is on its way to the subscribers.
  m.published_ms_ = now_ms32();
  return source;
}

float MapSource::value(MapStream stream, std::size_t s) const {
  switch (stream) {
    case MapStream::relevance: return relevance_[s];
    case MapStream::choice: return choice_[s];
    case MapStream::affordances: return affordance_weight_[s];
    default: return 0.0f;
  }
}

MapSource::Rgbw MapSource::supervoxel_colour(MapStream stream, std::size_t s) const {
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

MapSource::Rgbw MapSource::point_colour(MapStream stream, std::size_t i) const {
  const MapScene& g = *scene_;
  const std::uint8_t* rgb = &g.rgb_[3 * i];
  if (stream == MapStream::scene) return {rgb[0], rgb[1], rgb[2], 255};
  const std::uint32_t s = g.segment_[i];
  if (s == kNoSegment || s >= relevance_.size()) {
    // Outside every supervoxel: the camera's colour, dimmed, weight 0.
    return {static_cast<std::uint8_t>(rgb[0] / 3), static_cast<std::uint8_t>(rgb[1] / 3),
            static_cast<std::uint8_t>(rgb[2] / 3), 0};
  }
  return supervoxel_colour(stream, s);
}

std::shared_ptr<const std::string> MapSource::frame(MapStream stream) const {
  {
    std::lock_guard<std::mutex> lock(cache_mutex_);
    auto it = cache_.find(stream);
    if (it != cache_.end()) return it->second;
  }
  const std::size_t n = stream == MapStream::scene ? 0 : supervoxels();
  auto out = std::make_shared<std::string>(kValueHeaderBytes + kValueBytes * n, '\0');
  std::string& f = *out;
  std::memcpy(f.data(), "AFV2", 4);
  put<std::uint8_t>(f, 4, static_cast<std::uint8_t>(stream));
  put<std::uint8_t>(f, 5, live_ ? kValuesLive : 0);
  put<std::uint16_t>(f, 6, static_cast<std::uint16_t>(kValueHeaderBytes));
  put<std::int64_t>(f, 8, run_);
  put<std::int64_t>(f, 16, iteration_);
  put<std::uint64_t>(f, 24, scene_->id());
  put<std::uint32_t>(f, 32, static_cast<std::uint32_t>(n));
  put<std::uint32_t>(f, 36, published_ms_);
  put<std::int32_t>(f, 40, target_segment_);
  put<float>(f, 44, target_point_.x());
  put<float>(f, 48, target_point_.y());
  put<float>(f, 52, target_point_.z());
  put<float>(f, 56, stream == MapStream::choice ? choice_max_ : 1.0f);
  put<std::uint32_t>(f, 60, sequence_);
  char* colours = f.data() + kValueHeaderBytes;
  char* values = colours + 4 * n;
  for (std::size_t s = 0; s < n; ++s) {
    const Rgbw c = supervoxel_colour(stream, s);
    const std::uint8_t rgbw[4] = {c.r, c.g, c.b, c.w};
    std::memcpy(colours + 4 * s, rgbw, 4);
    const float v = value(stream, s);
    std::memcpy(values + 4 * s, &v, 4);
  }
  std::shared_ptr<const std::string> frame = std::move(out);
  std::lock_guard<std::mutex> lock(cache_mutex_);
  return cache_.emplace(stream, frame).first->second;
}

nlohmann::json MapSource::to_json(MapStream stream) const {
  nlohmann::json supervoxels = nlohmann::json::array();
  if (stream != MapStream::scene) {
    for (std::size_t s = 0; s < this->supervoxels(); ++s) {
      const Rgbw c = supervoxel_colour(stream, s);
      supervoxels.push_back({value(stream, s), c.r, c.g, c.b, c.w});
    }
  }
  nlohmann::json target = nullptr;
  if (!std::isnan(target_point_.x())) {
    target = {{"segment", target_segment_ >= 0 ? nlohmann::json(target_segment_) : nlohmann::json()},
              {"point", {target_point_.x(), target_point_.y(), target_point_.z()}}};
  }
  return {{"run", run_},
          {"iteration", iteration_},
          {"scene", std::to_string(scene_->id())},
          {"stream", to_string(stream)},
          {"sequence", sequence_},
          {"live", live_},
          {"max_value", stream == MapStream::choice ? choice_max_ : 1.0f},
          {"published_ms", published_ms_},
          {"target", target},
          {"supervoxels", std::move(supervoxels)}};
}

MapSource::Points MapSource::points(MapStream stream) const {
  const std::size_t n = scene_->size();
  const std::vector<float>& xyz = scene_->positions_;
  Points out;
  out.positions.reserve(n);
  out.colours.reserve(n);
  out.weights.reserve(n);
  // Each supervoxel's colour once, not once per point (a live map converts
  // every view for RViz); the points outside take point_colour's rule.
  std::vector<Rgbw> table;
  if (stream != MapStream::scene) {
    table.reserve(supervoxels());
    for (std::size_t k = 0; k < supervoxels(); ++k) table.push_back(supervoxel_colour(stream, k));
  }
  const std::vector<std::uint32_t>& segment = scene_->segment_;
  for (std::size_t i = 0; i < n; ++i) {
    const Rgbw c = stream != MapStream::scene && segment[i] < table.size() ? table[segment[i]] : point_colour(stream, i);
    out.positions.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    out.colours.push_back({c.r, c.g, c.b});
    out.weights.push_back(c.w / 255.0f);
  }
  return out;
}

}  // namespace affmap::server::live
