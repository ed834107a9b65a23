#pragma once
/// @file
/// The change detector (DESIGN.md step 7): did the target supervoxel change
/// between the clouds before and after an action? Both clouds come from a
/// fixed camera (the same frame).
///
/// A point of the before cloud is *gone* when either
/// - it moved away: its octree leaf (edge `resolution`) holds no point of the
///   after cloud (PCL's OctreePointCloudChangeDetector, after → before) and
///   no after point lies within `distance` of it (so depth noise and jitter
///   across a leaf boundary do not count); or
/// - it was replaced: after points lie within `distance` but none of its 8
///   nearest there has a colour within `colour_distance` (CIE ΔE*ab) of its
///   own, e.g. a green box swapped for a red one in the same place;
/// and it survives an outlier filter: at least `min_neighbours` other gone
/// points within `outlier_radius` (isolated flicker at depth edges is not a
/// change). When both clouds are organised with the same grid (a fixed
/// camera), a before point whose pixel now sees something nearer than it
/// (by more than `distance`) is *occluded*: neither gone nor counted. The
/// target changed when gone / (valid − occluded) ≥ `min_fraction`.
///
/// Kinect noise on a static table is 0 mm typically and 3–4 mm at the 95th
/// percentile, well under the 1.5 cm default distance.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"

namespace affmap::engine::perception {

struct ChangeOptions {
  /// Octree leaf edge, metres. Range [0.002, 0.2].
  float resolution = 0.01f;
  /// A before point with an after point this close is not gone, metres.
  /// Range [resolution / 2, 0.5].
  float distance = 0.015f;
  /// Outlier filter: a gone point needs at least min_neighbours gone points
  /// within outlier_radius (metres). min_neighbours 0 disables the filter.
  /// Ranges [0.002, 0.5] and [0, 100].
  float outlier_radius = 0.02f;
  int min_neighbours = 4;
  /// Colour change (CIE ΔE*ab between a point and its nearest after point)
  /// that makes a point gone; 0 disables the colour test. Range 0 or [5, 200].
  float colour_distance = 30.0f;
  /// Fraction of the target's visible points that must be gone. Range (0, 1].
  float min_fraction = 0.25f;
  /// When not 0, the surface the target lies on counts too: an adjacent
  /// supervoxel of the same surface — mean colour within this CIE ΔE*ab of
  /// the target's, normal within 30° of it, centroid within `distance` of
  /// the target's plane — that changed makes the target changed. A large
  /// flat face pushed within its own plane (a bowl's top moved 5 cm) changes
  /// at its edges, not where it was pushed. 0 (the default): the target
  /// alone. Range 0 or [1, 100].
  float surface_colour_distance = 0.0f;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// {"resolution", "distance", "outlier_radius", "min_neighbours",
///  "colour_distance", "min_fraction", "surface_colour_distance"}
nlohmann::json to_json(const ChangeOptions& options);
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
ChangeOptions change_options_from_json(const nlohmann::json& json);

/// The decision for one supervoxel.
struct ChangeResult {
  bool changed = false;
  /// gone_points / visible points (valid − occluded; 0 when none).
  float fraction = 0;
  std::size_t gone_points = 0;
  std::size_t valid_points = 0;
  std::size_t occluded_points = 0;
  /// The adjacent supervoxel of the target's surface whose change decided
  /// (ChangeOptions::surface_colour_distance); -1 when the target's own
  /// points decided.
  int surface_neighbour = -1;
};

class ChangeDetector {
 public:
  /// @throw affmap::Error when the options are invalid
  explicit ChangeDetector(ChangeOptions options = {});

  /// Point states, one per point of `before`.
  enum PointState : std::uint8_t { kKept = 0, kGone = 1, kOccluded = 2 };

  /// The state of every point of `before` (missing points: kKept).
  /// @throw affmap::Error when a cloud is inconsistent
  std::vector<std::uint8_t> gone_points(const core::Cloud& before, const core::Cloud& after) const;

  /// Did `target` (a segment of `before`'s segmentation) change?
  /// @throw affmap::Error when a cloud is inconsistent or a target index is
  ///        outside `before`
  ChangeResult detect(const core::Cloud& before, const core::Cloud& after,
                      const core::Segment& target) const;

  /// Did the target, or (when ChangeOptions::surface_colour_distance is not
  /// 0) an adjacent supervoxel of its surface, change? The counts are the
  /// target's own.
  /// @throw affmap::Error as detect(), or when target_id is not a segment
  ChangeResult detect_on_surface(const core::Cloud& before, const core::Cloud& after,
                                 const core::Segmentation& segmentation, std::uint32_t target_id) const;

  /// detect_on_surface() from precomputed point states (gone_points()).
  /// @throw affmap::Error as decide(), or when target_id is not a segment
  ChangeResult decide_on_surface(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                                 const core::Segmentation& segmentation, std::uint32_t target_id) const;

  /// The adjacent supervoxels of `target_id` that lie on its surface (see
  /// ChangeOptions::surface_colour_distance), ascending; empty when that is 0.
  std::vector<std::uint32_t> same_surface(const core::Cloud& before, const core::Segmentation& segmentation,
                                          std::uint32_t target_id) const;

  /// The decision for every segment of `before`, from one gone_points() pass.
  /// @throw affmap::Error as detect()
  std::vector<ChangeResult> detect_all(const core::Cloud& before, const core::Cloud& after,
                                       const core::Segmentation& segmentation) const;

  /// The decision from precomputed point states.
  /// @throw affmap::Error when a target index is outside `gone`
  ChangeResult decide(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                      const core::Segment& target) const;

  const ChangeOptions& options() const { return options_; }

 private:
  /// Point states of `before`; only the points in `only` (when not null)
  /// are examined, against the after points near them.
  std::vector<std::uint8_t> states(const core::Cloud& before, const core::Cloud& after,
                                   const std::vector<std::uint32_t>* only) const;
  /// The target's decision, then its surface's (`surface`: same_surface()).
  ChangeResult decide_with_surface(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                                   const core::Segmentation& segmentation, std::uint32_t target_id,
                                   const std::vector<std::uint32_t>& surface) const;

  ChangeOptions options_;
};

}  // namespace affmap::engine::perception
