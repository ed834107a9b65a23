#pragma once
/// @file
/// How targets are chosen.

#include <nlohmann/json_fwd.hpp>

namespace affmap::engine::explore {

enum class Strategy {
  cmm,    ///< the seed paper: roulette on u(x)·(1 − c(x)), filtered by requirements
  random  ///< baseline: uniform over the supervoxels; for a composite
          ///< affordance, proportional to its requirements' relevance (the
          ///< CMM's filter without its u(x)·(1 − c(x)))
};

/// Exploration that covers the scene (off by default: the seed paper's
/// choice alone). The CMM's choice weight w(x) = u(x)(1 − c(x)) can be near 0
/// on whole objects the model is wrongly sure about (their features resemble
/// a fixed surface's) and near 1 on one ambiguous object, which then takes a
/// quarter of the interactions. With coverage the weight becomes
///   w'(x) = (w(x) + floor · mean_s w(s)) · exp(−n(x) / visits),
/// n(x): the past interactions whose target lies within `radius` of x's
/// centroid (camera frame; the camera does not move during a run). Every
/// supervoxel keeps a share of the choice, and a place already acted on is
/// chosen less the more it was.
struct Coverage {
  /// Metres; 0 turns coverage off. Range 0 or [0.005, 1].
  double radius = 0.0;
  /// Interactions that divide a place's weight by e. Range (0, 1000].
  double visits = 2.0;
  /// Share of the scene's mean weight every supervoxel gets. Range [0, 10].
  double floor = 0.0;
  bool on() const { return radius > 0.0; }
};

struct ExplorationOptions {
  Strategy strategy = Strategy::cmm;
  Coverage coverage;
  /// Targets that may be found unreachable in one scene before the scene is
  /// given up (observed anew). Range [1, 10000].
  int max_unreachable_per_scene = 50;
  /// Metres; 0 turns it off. A supervoxel whose points lie further than this
  /// from their plane (the square root of the smallest eigenvalue of their
  /// covariance) is never chosen, by any strategy: it straddles an edge, an
  /// object and what lies behind it, and has no surface to act on. A scene
  /// where it would leave nothing keeps every supervoxel. Range 0 or
  /// [0.001, 0.5].
  double max_thickness = 0.0;
  /// Points; 0 turns it off. A supervoxel of fewer valid points than this
  /// is never chosen, by any strategy: a handful of points (the mixed depths
  /// at an object's silhouette) has no surface to act on, and its features
  /// are noise the classifier is unsure of. A scene where it would leave
  /// nothing keeps every supervoxel. Range 0 or [1, 100000].
  int min_points = 0;
  /// Cosine; 0 turns it off. A supervoxel whose normal makes with the
  /// camera's ray to its centroid an angle whose cosine is below this (a
  /// surface seen edge-on) is never chosen, by any strategy: on a depth
  /// camera most such supervoxels are the veil of mixed depths between an
  /// object's silhouette and what lies behind it, on no surface, where an
  /// action meets nothing or the object's edge. The camera is at the origin
  /// of the cloud's frame (its optical frame). A scene where it would leave
  /// nothing keeps every supervoxel. Range 0 or [0.01, 0.9].
  double min_facing = 0.0;
  /// The CMM's choice weight times the density of the scene around x to
  /// this power (0: off, the paper's weight alone): uncertainty sampling
  /// weighted by information density, so that the choice goes to what is
  /// both uncertain and like much of the scene, rather than to rare,
  /// ambiguous features (a few mixed-depth points at a silhouette). The
  /// density of x is the mean over the scene's supervoxels s, each counted
  /// by its requirements' probability (what a composite affordance chooses
  /// among), of exp(−‖f(x) − f(s)‖² / h²), h² the median squared distance
  /// between the scene's features: independent of the features' scale.
  /// Range [0, 4].
  double density = 0.0;
  /// The CMM's choice weight (and its bootstrap's) times the novelty of x
  /// to this power (0: off): min(d²(x) / h², 1), d²(x) the squared distance
  /// from f(x) to the closest feature the classifier has learnt from, h² the
  /// median squared distance between the scene's features. A supervoxel
  /// like one already acted on is drawn less, one unlike any a full share:
  /// diversity in feature space, where coverage is diversity in the scene.
  /// Independent of the features' scale. The random strategy ignores it.
  /// Range [0, 4].
  double novelty = 0.0;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

nlohmann::json to_json(const ExplorationOptions& options);
/// @throw affmap::Error on an unknown key or a bad value, naming it ("exploration.<key>")
ExplorationOptions exploration_from_json(const nlohmann::json& json);

}  // namespace affmap::engine::explore
