#include "engine/perception/change_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/octree/octree_pointcloud_changedetector.h>

#include "engine/core/error.h"
#include "engine/core/options_json.h"
#include "engine/perception/internal/pcl_convert.h"
#include "engine/perception/lab.h"
#include "engine/perception/workspace.h"

namespace affmap::engine::perception {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

/// Indices (into `b`) of the points of `b` whose leaf has no point of `a`.
pcl::Indices in_new_leaves(const Cloud::Ptr& a, const Cloud::Ptr& b, float resolution) {
  pcl::octree::OctreePointCloudChangeDetector<pcl::PointXYZ> octree(resolution);
  octree.setInputCloud(a);
  octree.addPointsFromInputCloud();
  octree.switchBuffers();
  octree.setInputCloud(b);
  octree.addPointsFromInputCloud();
  pcl::Indices found;
  octree.getPointIndicesFromNewVoxels(found);
  std::sort(found.begin(), found.end());
  return found;
}

/// The valid points of `cloud` among `indices`; out receives their indices.
Cloud::Ptr subset(const core::Cloud& cloud, const std::vector<std::uint32_t>& indices, std::vector<int>* out) {
  Cloud::Ptr c(new Cloud);
  out->clear();
  for (std::uint32_t i : indices) {
    const core::Point& p = cloud.points[i];
    if (!p.valid()) continue;
    c->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    out->push_back(static_cast<int>(i));
  }
  return c;
}

/// The valid points of `cloud` inside the bounding box of `of` grown by `margin`.
Cloud::Ptr near(const core::Cloud& cloud, const Cloud& of, float margin, std::vector<int>* out) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const auto& p : of) lo = lo.cwiseMin(p.getVector3fMap()), hi = hi.cwiseMax(p.getVector3fMap());
  lo.array() -= margin;
  hi.array() += margin;
  Cloud::Ptr c(new Cloud);
  out->clear();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const core::Point& p = cloud.points[i];
    if (!p.valid() || p.x < lo.x() || p.y < lo.y() || p.z < lo.z() || p.x > hi.x() || p.y > hi.y() ||
        p.z > hi.z()) {
      continue;
    }
    c->push_back(pcl::PointXYZ(p.x, p.y, p.z));
    out->push_back(static_cast<int>(i));
  }
  return c;
}

float delta_e(const core::Point& p, const core::Point& q) {
  const Lab a = srgb_to_lab(p.r, p.g, p.b), b = srgb_to_lab(q.r, q.g, q.b);
  return std::sqrt((a.l - b.l) * (a.l - b.l) + (a.a - b.a) * (a.a - b.a) + (a.b - b.b) * (a.b - b.b));
}

/// Why a before point has no after point like it nearby.
enum class Miss : std::uint8_t {
  none,        ///< an after point within `distance` has a similar colour
  moved,       ///< its leaf holds no after point, and none lies within `distance`
  recoloured,  ///< after points lie within `distance`, none of a similar colour
};

/// The Miss of every point of `b` against the after points `a`.
std::vector<Miss> misses(const Cloud::Ptr& a, const Cloud& b, const std::vector<int>& a_index,
                         const std::vector<int>& b_index, const core::Cloud& after, const core::Cloud& before,
                         const std::vector<std::uint8_t>& in_new_leaf, const ChangeOptions& o) {
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(a);
  constexpr int kColourNeighbours = 8;
  pcl::Indices nn(kColourNeighbours);
  std::vector<float> d2(kColourNeighbours);
  std::vector<Miss> out(b.size(), Miss::none);
  const float limit = o.distance * o.distance;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (!in_new_leaf[i] && o.colour_distance <= 0.0f) continue;
    const int k = tree.nearestKSearch(b[i], o.colour_distance > 0.0f ? kColourNeighbours : 1, nn, d2);
    if (k == 0 || d2[0] > limit) {
      if (in_new_leaf[i]) out[i] = Miss::moved;
      continue;
    }
    if (o.colour_distance <= 0.0f) continue;
    // Replaced when no after point within `distance` has a similar colour
    // (the best of the nearest few: jitter misaligns colour edges).
    const core::Point& p = before.points[static_cast<std::size_t>(b_index[i])];
    float best = std::numeric_limits<float>::max();
    for (int j = 0; j < k && d2[static_cast<std::size_t>(j)] <= limit; ++j) {
      const auto q = static_cast<std::size_t>(a_index[static_cast<std::size_t>(nn[static_cast<std::size_t>(j)])]);
      best = std::min(best, delta_e(p, after.points[q]));
    }
    if (best > o.colour_distance) out[i] = Miss::recoloured;
  }
  return out;
}

/// For each point of `surfaces` (after points, camera frame): did the before
/// cloud have a point within `radius` of it, i.e. was that surface there?
std::vector<bool> existed_before(const core::Cloud& before, const Cloud& surfaces, float radius) {
  std::vector<bool> out(surfaces.size(), false);
  if (surfaces.empty()) return out;
  std::vector<int> index;
  const Cloud::Ptr near_before = near(before, surfaces, radius, &index);
  if (near_before->empty()) return out;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(near_before);
  pcl::Indices nn(1);
  std::vector<float> d2(1);
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    out[i] = tree.nearestKSearch(surfaces[i], 1, nn, d2) > 0 && d2[0] <= radius * radius;
  }
  return out;
}

bool same_grid(const core::Cloud& before, const core::Cloud& after) {
  return before.organised() && before.width == after.width && before.height == after.height;
}

/// The members of `points` (indices into `b`) with ≥ k others within r.
pcl::Indices without_outliers(const Cloud& b, const pcl::Indices& points, float r, int k) {
  if (k <= 0 || points.empty()) return points;
  Cloud::Ptr subset(new Cloud);
  for (pcl::index_t i : points) subset->push_back(b[i]);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(subset);
  pcl::Indices nn, out;
  std::vector<float> d2;
  for (std::size_t j = 0; j < points.size(); ++j) {
    // radiusSearch counts the point itself.
    if (tree.radiusSearch((*subset)[j], r, nn, d2, static_cast<unsigned>(k) + 1) > k) {
      out.push_back(points[j]);
    }
  }
  return out;
}

/// After points near some before points, and a tree over them.
struct AfterNear {
  Cloud::Ptr points;
  std::vector<int> index;  // into the after cloud
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

/// The colour distance (CIE L*a*b*, lightness at half weight) between the
/// mean colour of the target's valid points and the mean colour of their
/// nearest after points within `distance` (from `near`), and how many
/// points had one.
std::pair<float, std::size_t> mean_colour_shift(const core::Cloud& before, const core::Cloud& after,
                                                const std::vector<std::uint32_t>& target, const AfterNear& near,
                                                float distance) {
  if (near.points->empty()) return {0.0f, 0};
  pcl::Indices nn(1);
  std::vector<float> d2(1);
  double dl = 0, da = 0, db = 0;
  std::size_t n = 0;
  for (const std::uint32_t i : target) {
    const core::Point& p = before.points[i];
    if (!p.valid()) continue;
    if (near.tree.nearestKSearch(pcl::PointXYZ(p.x, p.y, p.z), 1, nn, d2) == 0 || d2[0] > distance * distance) {
      continue;
    }
    const core::Point& q = after.points[static_cast<std::size_t>(near.index[static_cast<std::size_t>(nn[0])])];
    const Lab x = srgb_to_lab(p.r, p.g, p.b), y = srgb_to_lab(q.r, q.g, q.b);
    dl += y.l - x.l, da += y.a - x.a, db += y.b - x.b;
    ++n;
  }
  if (n == 0) return {0.0f, 0};
  dl /= static_cast<double>(n), da /= static_cast<double>(n), db /= static_cast<double>(n);
  // Lightness counts half: on a real table the shadow of an object that
  // moved changes it (real mOSD pairs: 10 table supervoxels of 1,957 flagged
  // with it counted fully, 3 at half, 0 without; the simulator casts no
  // shadow, and a grey bowl slid off a beige table differs in lightness).
  dl *= 0.5;
  return {static_cast<float>(std::sqrt(dl * dl + da * da + db * db)), n};
}

/// The after points near the target's valid points (all of them: `all`).
std::unique_ptr<AfterNear> after_near(const core::Cloud& before, const core::Cloud& after,
                                      const std::vector<std::uint32_t>* target, float distance) {
  auto out = std::make_unique<AfterNear>();
  if (target) {
    std::vector<int> b_index;
    const Cloud::Ptr b = subset(before, *target, &b_index);
    out->points = b->empty() ? Cloud::Ptr(new Cloud) : near(after, *b, distance, &out->index);
  } else {
    out->points = internal::to_pcl_xyz_valid(after, &out->index);
  }
  if (!out->points->empty()) out->tree.setInputCloud(out->points);
  return out;
}

void check_range(const char* name, double value, double lo, double hi, bool open_lo = false) {
  core::check_range("change detector", name, value, lo, hi,
                    open_lo ? core::LowerBound::open : core::LowerBound::closed);
}

}  // namespace

void ChangeOptions::validate() const {
  check_range("resolution", resolution, 0.002, 0.2);
  check_range("distance", distance, resolution / 2.0, 0.5);
  check_range("outlier_radius", outlier_radius, 0.002, 0.5);
  check_range("min_neighbours", min_neighbours, 0, 100);
  check_range("min_fraction", min_fraction, 0.0, 1.0, true);
  check_range("new_surface_distance", new_surface_distance, distance, 0.5);
  if (colour_distance != 0.0f) check_range("colour_distance", colour_distance, 5.0, 200.0);
  if (surface_colour_distance != 0.0f) check_range("surface_colour_distance", surface_colour_distance, 1.0, 100.0);
  check_range("surface_radius", surface_radius, 0.0, 1.0);
  if (segment_colour_distance != 0.0f) check_range("segment_colour_distance", segment_colour_distance, 2.0, 100.0);
}

ChangeDetector::ChangeDetector(ChangeOptions options) : options_(options) { options_.validate(); }

core::Cloud ChangeDetector::crop_after(const core::Cloud& after, const core::Cloud& before,
                                      const WorkspaceBox& box) const {
  core::Cloud out = crop(after, box);
  if (!same_grid(before, after)) return out;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const core::Point& q = after.points[i];
    const core::Point& p = before.points[i];
    // Beyond the box but not in front of what the pixel saw: the floor where
    // a pushed object stood is evidence that it left.
    if (!out.points[i].valid() && q.valid() && p.valid() && q.z >= p.z - options_.distance) out.points[i] = q;
  }
  return out;
}

std::vector<std::uint8_t> ChangeDetector::gone_points(const core::Cloud& before,
                                                      const core::Cloud& after) const {
  return states(before, after, nullptr);
}

std::vector<std::uint8_t> ChangeDetector::states(const core::Cloud& before, const core::Cloud& after,
                                                 const std::vector<std::uint32_t>* only) const {
  before.validate();
  after.validate();
  std::vector<std::uint8_t> out(before.size(), kKept);
  std::vector<int> b_index;
  const Cloud::Ptr b = only ? subset(before, *only, &b_index) : internal::to_pcl_xyz_valid(before, &b_index);
  if (b->empty()) return out;
  std::vector<int> a_index;
  const Cloud::Ptr a = only ? near(after, *b, options_.distance + options_.resolution, &a_index)
                            : internal::to_pcl_xyz_valid(after, &a_index);
  std::vector<Miss> miss(b->size(), Miss::moved);  // no after point near: every one moved
  if (!a->empty()) {
    std::vector<std::uint8_t> in_new_leaf(b->size(), 0);
    for (pcl::index_t i : in_new_leaves(a, b, options_.resolution)) in_new_leaf[static_cast<std::size_t>(i)] = 1;
    miss = misses(a, *b, a_index, b_index, after, before, in_new_leaf, options_);
  }
  std::vector<std::uint8_t> state(b->size(), kKept);
  for (std::size_t j = 0; j < b->size(); ++j) state[j] = miss[j] == Miss::none ? kKept : kGone;
  if (same_grid(before, after)) {
    // The camera's own evidence at each point's pixel: nothing (no depth),
    // or something nearer — there before (occluded) or not (covered).
    Cloud in_front;
    std::vector<std::size_t> in_front_of;
    for (std::size_t j = 0; j < b->size(); ++j) {
      const auto i = static_cast<std::size_t>(b_index[j]);
      const core::Point& q = after.points[i];
      if (!q.valid()) {
        if (miss[j] == Miss::moved) state[j] = kUnseen;
      } else if (q.z < before.points[i].z - options_.distance) {
        in_front.push_back(pcl::PointXYZ(q.x, q.y, q.z));
        in_front_of.push_back(j);
      }
    }
    const std::vector<bool> existed = existed_before(before, in_front, options_.new_surface_distance);
    for (std::size_t k = 0; k < in_front_of.size(); ++k) state[in_front_of[k]] = existed[k] ? kOccluded : kCovered;
  }
  pcl::Indices changed;
  for (std::size_t j = 0; j < b->size(); ++j) {
    if (state[j] == kGone || state[j] == kCovered) changed.push_back(static_cast<pcl::index_t>(j));
  }
  // An isolated change is flicker at a depth edge: kept.
  std::vector<std::uint8_t> filtered = state;
  for (pcl::index_t j : changed) filtered[static_cast<std::size_t>(j)] = kKept;
  for (pcl::index_t j : without_outliers(*b, changed, options_.outlier_radius, options_.min_neighbours)) {
    filtered[static_cast<std::size_t>(j)] = state[static_cast<std::size_t>(j)];
  }
  for (std::size_t j = 0; j < b->size(); ++j) out[static_cast<std::size_t>(b_index[j])] = filtered[j];
  return out;
}

ChangeResult ChangeDetector::decide(const core::Cloud& before, const std::vector<std::uint8_t>& states,
                                    const core::Segment& target) const {
  ChangeResult r;
  for (std::uint32_t i : target.point_indices) {
    if (i >= states.size() || i >= before.size()) {
      throw Error("target segment " + std::to_string(target.id) + " has point index " +
                  std::to_string(i) + " outside the before cloud (" + std::to_string(before.size()) +
                  " points)");
    }
    if (!before.points[i].valid()) continue;
    ++r.valid_points;
    r.gone_points += states[i] == kGone;
    r.covered_points += states[i] == kCovered;
    r.occluded_points += states[i] == kOccluded;
    r.unseen_points += states[i] == kUnseen;
  }
  const std::size_t evidence = r.evidence();
  r.decided = evidence > 0;
  r.fraction = r.decided ? static_cast<float>(r.gone_points + r.covered_points) / static_cast<float>(evidence) : 0.0f;
  r.changed = r.decided && r.fraction >= options_.min_fraction;
  return r;
}

ChangeResult ChangeDetector::detect(const core::Cloud& before, const core::Cloud& after,
                                    const core::Segment& target) const {
  for (std::uint32_t i : target.point_indices) {
    if (i >= before.size()) {
      throw Error("target segment " + std::to_string(target.id) + " has point index " +
                  std::to_string(i) + " outside the before cloud (" + std::to_string(before.size()) +
                  " points)");
    }
  }
  ChangeResult r = decide(before, states(before, after, &target.point_indices), target);
  recolour(before, after, target, r);
  return r;
}

void ChangeDetector::recolour(const core::Cloud& before, const core::Cloud& after, const core::Segment& target,
                              ChangeResult& r, const void* near_all) const {
  if (options_.segment_colour_distance == 0.0f || r.changed || !r.decided) return;
  std::unique_ptr<AfterNear> own;
  const AfterNear* near = static_cast<const AfterNear*>(near_all);
  if (!near) {
    own = after_near(before, after, &target.point_indices, options_.distance);
    near = own.get();
  }
  const auto [shift, matched] = mean_colour_shift(before, after, target.point_indices, *near, options_.distance);
  r.colour_shift = shift;
  if (2 * matched >= r.evidence() && shift >= options_.segment_colour_distance) {
    r.changed = r.recoloured = true;
  }
}

std::vector<std::uint32_t> ChangeDetector::same_surface(const core::Cloud& before,
                                                        const core::Segmentation& segmentation,
                                                        std::uint32_t target_id) const {
  if (target_id >= segmentation.segments.size()) {
    throw Error("target segment " + std::to_string(target_id) + " is not one of the " +
                std::to_string(segmentation.segments.size()) + " segments");
  }
  std::vector<std::uint32_t> out;
  if (options_.surface_colour_distance == 0.0f || target_id >= segmentation.adjacency.size()) return out;
  const auto mean_lab = [&](const core::Segment& s) {
    double r = 0, g = 0, b = 0;
    std::size_t n = 0;
    for (const std::uint32_t i : s.point_indices) {
      if (i >= before.size() || !before.points[i].valid()) continue;
      r += before.points[i].r, g += before.points[i].g, b += before.points[i].b, ++n;
    }
    if (n == 0) return std::optional<Lab>();
    const auto channel = [n](double v) { return static_cast<std::uint8_t>(std::lround(v / static_cast<double>(n))); };
    return std::optional<Lab>(srgb_to_lab(channel(r), channel(g), channel(b)));
  };
  const core::Segment& target = segmentation.segments[target_id];
  const std::optional<Lab> colour = mean_lab(target);
  if (!colour) return out;
  const float cos_30 = 0.8660254f;
  const auto on_surface = [&](const core::Segment& s) {
    if (s.normal.dot(target.normal) < cos_30) return false;
    if (std::abs((s.centroid - target.centroid).dot(target.normal)) > options_.distance) return false;
    if (options_.surface_radius > 0.0f && (s.centroid - target.centroid).norm() > options_.surface_radius) {
      return false;
    }
    const std::optional<Lab> other = mean_lab(s);
    if (!other) return false;
    const float de = std::sqrt((other->l - colour->l) * (other->l - colour->l) +
                               (other->a - colour->a) * (other->a - colour->a) +
                               (other->b - colour->b) * (other->b - colour->b));
    return de <= options_.surface_colour_distance;
  };
  // Breadth first from the target: its neighbours, and with surface_radius
  // theirs, every one judged against the target itself (so that the
  // surface cannot drift, colour by colour, onto another).
  std::vector<std::uint8_t> seen(segmentation.segments.size(), 0);
  seen[target_id] = 1;
  std::vector<std::uint32_t> frontier{target_id};
  while (!frontier.empty()) {
    std::vector<std::uint32_t> next;
    for (const std::uint32_t i : frontier) {
      if (i >= segmentation.adjacency.size()) continue;
      for (const std::uint32_t j : segmentation.adjacency[i]) {
        if (j >= segmentation.segments.size() || seen[j]) continue;
        seen[j] = 1;
        if (!on_surface(segmentation.segments[j])) continue;
        out.push_back(j);
        if (options_.surface_radius > 0.0f) next.push_back(j);
      }
    }
    frontier.swap(next);
  }
  std::sort(out.begin(), out.end());
  return out;
}

ChangeResult ChangeDetector::detect_on_surface(const core::Cloud& before, const core::Cloud& after,
                                               const core::Segmentation& segmentation,
                                               std::uint32_t target_id) const {
  const std::vector<std::uint32_t> surface = same_surface(before, segmentation, target_id);
  const core::Segment& target = segmentation.segments[target_id];
  if (surface.empty()) return detect(before, after, target);
  std::vector<std::uint32_t> points = target.point_indices;
  for (const std::uint32_t j : surface) {
    const auto& more = segmentation.segments[j].point_indices;
    points.insert(points.end(), more.begin(), more.end());
  }
  for (std::uint32_t i : points) {
    if (i >= before.size()) {
      throw Error("segment point index " + std::to_string(i) + " outside the before cloud (" +
                  std::to_string(before.size()) + " points)");
    }
  }
  ChangeResult r = decide_with_surface(before, states(before, after, &points), segmentation, target_id, surface);
  recolour(before, after, target, r);
  return r;
}

ChangeResult ChangeDetector::decide_on_surface(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                                               const core::Segmentation& segmentation,
                                               std::uint32_t target_id) const {
  return decide_with_surface(before, gone, segmentation, target_id, same_surface(before, segmentation, target_id));
}

ChangeResult ChangeDetector::decide_with_surface(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                                                 const core::Segmentation& segmentation, std::uint32_t target_id,
                                                 const std::vector<std::uint32_t>& surface) const {
  ChangeResult r = decide(before, gone, segmentation.segments[target_id]);
  if (r.changed) return r;
  for (const std::uint32_t j : surface) {
    // A neighbour counts when its surface left it (gone points); one that
    // something else came to cover says nothing of the target's surface.
    ChangeResult n = decide(before, gone, segmentation.segments[j]);
    n.fraction = n.decided ? static_cast<float>(n.gone_points) / static_cast<float>(n.evidence()) : 0.0f;
    if (n.decided && n.fraction >= options_.min_fraction) {
      r.changed = r.decided = true;  // the surface's change is evidence enough
      r.surface_neighbour = static_cast<int>(j);
      break;
    }
  }
  return r;
}

std::vector<ChangeResult> ChangeDetector::detect_all(const core::Cloud& before, const core::Cloud& after,
                                                     const core::Segmentation& segmentation) const {
  const std::vector<std::uint8_t> gone = gone_points(before, after);
  std::vector<ChangeResult> out;
  out.reserve(segmentation.segments.size());
  const auto near = options_.segment_colour_distance != 0.0f ? after_near(before, after, nullptr, 0.0f) : nullptr;
  for (const core::Segment& s : segmentation.segments) {
    out.push_back(decide(before, gone, s));
    if (near) recolour(before, after, s, out.back(), near.get());
  }
  return out;
}

std::vector<ChangeResult> ChangeDetector::detect_all_on_surface(const core::Cloud& before, const core::Cloud& after,
                                                                const core::Segmentation& segmentation) const {
  const std::vector<std::uint8_t> gone = gone_points(before, after);
  const auto near = options_.segment_colour_distance != 0.0f ? after_near(before, after, nullptr, 0.0f) : nullptr;
  std::vector<ChangeResult> out;
  out.reserve(segmentation.segments.size());
  for (const core::Segment& s : segmentation.segments) {
    out.push_back(decide_on_surface(before, gone, segmentation, s.id));
    if (near) recolour(before, after, s, out.back(), near.get());
  }
  return out;
}

}  // namespace affmap::engine::perception
