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
/// When both clouds are organised with the same grid (a fixed camera), what
/// the camera sees at the point's own pixel after is evidence too:
/// - no depth there (a missing return) and no after point within `distance`:
///   *unseen* — no evidence either way, not counted;
/// - a surface nearer than the point (by more than `distance`) that the
///   before cloud already had (a before point within `new_surface_distance`
///   of it): the point is *occluded* by something that was there and is now
///   seen across that pixel — camera jitter, which shifts surfaces by up to
///   2–3 cm in camera coordinates at 1.5 m and, on a surface seen at a
///   grazing angle, a pixel's depth by 5–10 cm; not counted;
/// - a nearer surface the before cloud did not have: the point is *covered*
///   by something new in front of it — the target itself toppled or stood
///   up toward the camera, or another object came in front — which is a
///   change of the scene at that pixel, and counts as one (the simulator's
///   ground truth calls a target covered by others changed too).
/// A target can also change as a whole without a point changing: a thin
/// thing (a coaster, a plate, the floor of a bowl) slid off leaves the table
/// a few millimetres below, of a colour a point's noise and texture keep
/// within `colour_distance`. With `segment_colour_distance` set, the target
/// is *recoloured* when the mean colour, after, of the nearest after point
/// (within `distance`) of each of its points differs from its own mean
/// colour by that much (CIE L*a*b* distance with the lightness difference
/// halved: a shadow that moves with an object changes lightness on a real
/// table): averaged over a few hundred points, noise and texture cancel, a
/// surface that left does not.
/// Gone and covered points must survive an outlier filter: at least
/// `min_neighbours` other changed points within `outlier_radius` (isolated
/// flicker at depth edges is not a change). The *evidence* is the valid
/// points less the occluded and unseen ones; the target changed when
/// (gone + covered) / evidence ≥ `min_fraction`, and is *undecided* when
/// there is no evidence at all (no valid point before, or every one occluded
/// or unseen): that is not "no change".
///
/// Kinect noise on a static table is 0 mm typically and 3–4 mm at the 95th
/// percentile, well under the 1.5 cm default distance.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/cloud.h"
#include "engine/core/segmentation.h"
#include "engine/perception/workspace.h"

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
  /// Fraction of the target's points with evidence that must be gone or
  /// covered. Range (0, 1].
  float min_fraction = 0.25f;
  /// A surface seen in front of a before point is new (the point is
  /// covered) when no before point lies within this distance of it, metres;
  /// else it was there (the point is occluded). Range [distance, 0.5].
  float new_surface_distance = 0.03f;
  /// When not 0, the surface the target lies on counts too: an adjacent
  /// supervoxel of the same surface — mean colour within this CIE ΔE*ab of
  /// the target's, normal within 30° of it, centroid within `distance` of
  /// the target's plane — that changed by its gone points (one that
  /// something else came to cover says nothing of the target's surface)
  /// makes the target changed. A large flat face pushed within its own plane
  /// (a bowl's top moved 5 cm) changes at its edges, not where it was
  /// pushed. 0 (the default): the target alone. Range 0 or [1, 100].
  float surface_colour_distance = 0.0f;
  /// With the surface on: 0 (the default) counts the target's adjacent
  /// supervoxels only; a radius (metres) counts every supervoxel of the
  /// surface reached from the target through adjacent ones of the same
  /// surface, each judged against the target, whose centroid lies within it
  /// of the target's: a book's top slid 3 cm changes along its far edges.
  /// Range [0, 1].
  float surface_radius = 0.0f;
  /// When not 0, the target changed when its mean colour moved this far
  /// (L*a*b*, lightness halved: see the file comment) over at least half of its evidence
  /// points. 0 (the default): off. Range 0 or [2, 100].
  float segment_colour_distance = 0.0f;

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// {"resolution", "distance", "outlier_radius", "min_neighbours",
///  "colour_distance", "min_fraction", "new_surface_distance",
///  "surface_colour_distance", "surface_radius", "segment_colour_distance"}
nlohmann::json to_json(const ChangeOptions& options);
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
ChangeOptions change_options_from_json(const nlohmann::json& json);

/// The decision for one supervoxel.
struct ChangeResult {
  bool changed = false;
  /// False when none of its points gave evidence (see the file comment):
  /// then `changed` is false but means "undecided", not "no change".
  bool decided = false;
  /// (gone + covered) / evidence; 0 when undecided.
  float fraction = 0;
  std::size_t gone_points = 0;
  std::size_t covered_points = 0;
  std::size_t valid_points = 0;
  std::size_t occluded_points = 0;
  std::size_t unseen_points = 0;
  /// The distance (lightness halved) between the target's mean colour and that of its points' nearest
  /// after points (ChangeOptions::segment_colour_distance; 0 when off or not
  /// needed), and whether it decided the change.
  float colour_shift = 0;
  bool recoloured = false;
  /// Valid points less the occluded and unseen ones.
  std::size_t evidence() const { return valid_points - occluded_points - unseen_points; }
  /// The adjacent supervoxel of the target's surface whose change decided
  /// (ChangeOptions::surface_colour_distance); -1 when the target's own
  /// points decided.
  int surface_neighbour = -1;
};

class ChangeDetector {
 public:
  /// @throw affmap::Error when the options are invalid
  explicit ChangeDetector(ChangeOptions options = {});

  /// Point states, one per point of `before` (see the file comment).
  enum PointState : std::uint8_t { kKept = 0, kGone = 1, kOccluded = 2, kCovered = 3, kUnseen = 4 };

  /// `after` cropped to compare with a `before` cropped to `box` (the
  /// explorer's scenes are): as crop(), except that, on a shared camera grid,
  /// a point beyond the box that is not in front of the before point of its
  /// pixel is kept — the floor where a pushed object stood is evidence that
  /// it left. One in front of it (an occluder outside the workspace, such as
  /// an arm above the table) stays missing: no evidence.
  /// @throw affmap::Error when a cloud or the box is invalid
  core::Cloud crop_after(const core::Cloud& after, const core::Cloud& before, const WorkspaceBox& box) const;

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

  /// The supervoxels around `target_id` that lie on its surface (see
  /// ChangeOptions::surface_colour_distance and surface_radius), ascending;
  /// empty when surface_colour_distance is 0.
  std::vector<std::uint32_t> same_surface(const core::Cloud& before, const core::Segmentation& segmentation,
                                          std::uint32_t target_id) const;

  /// The decision for every segment of `before`, from one gone_points() pass
  /// (and the whole-target colour test, when it is on).
  /// @throw affmap::Error as detect()
  std::vector<ChangeResult> detect_all(const core::Cloud& before, const core::Cloud& after,
                                       const core::Segmentation& segmentation) const;

  /// detect_on_surface() for every segment of `before`, from one
  /// gone_points() pass (the outlier filter sees the whole frame).
  /// @throw affmap::Error as detect()
  std::vector<ChangeResult> detect_all_on_surface(const core::Cloud& before, const core::Cloud& after,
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
  /// Applies the whole-target colour test to an unchanged, decided `r`;
  /// `near_all`: the after points' search structure when it is shared.
  void recolour(const core::Cloud& before, const core::Cloud& after, const core::Segment& target,
                ChangeResult& r, const void* near_all = nullptr) const;
  /// The target's decision, then its surface's (`surface`: same_surface()).
  ChangeResult decide_with_surface(const core::Cloud& before, const std::vector<std::uint8_t>& gone,
                                   const core::Segmentation& segmentation, std::uint32_t target_id,
                                   const std::vector<std::uint32_t>& surface) const;

  ChangeOptions options_;
};

}  // namespace affmap::engine::perception
