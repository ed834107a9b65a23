#pragma once
/// @file
/// The affordances map (DESIGN.md): several relevance maps merged, one colour
/// per affordance, weights under a threshold set to zero, colours blended
/// where several affordances hold.

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "engine/core/image.h"

namespace affmap::engine::perception {

/// One affordance's relevance map (one weight in [0, 1] per supervoxel) and
/// its display colour.
struct AffordanceLayer {
  std::string name;
  Eigen::VectorXf weights;
  core::Rgb colour;
};

struct AffordancesMapOptions {
  /// Weights strictly below it become 0. Range [0, 1].
  float threshold = 0.5f;
  /// Colour of a supervoxel where no affordance holds.
  core::Rgb none{96, 96, 96};

  /// @throw affmap::Error naming the field and value when out of range
  void validate() const;
};

/// {"threshold": 0.5, "none": "#606060"}
nlohmann::json to_json(const AffordancesMapOptions& options);
/// @throw affmap::Error on an unknown key, a wrong type or a bad value, naming the key
AffordancesMapOptions affordances_map_options_from_json(const nlohmann::json& json);

struct AffordancesMap {
  std::vector<std::string> names;
  /// A × N: weights[k][i] of affordance k at supervoxel i after thresholding.
  Eigen::MatrixXf weights;
  /// Per supervoxel: the weight-averaged colour of the affordances that hold
  /// (Σ w_k c_k / Σ w_k), or options.none.
  std::vector<core::Rgb> colours;
};

/// Merges the layers (in their order).
/// @throw affmap::Error when there is no layer, the layers' sizes differ, a
///        weight is outside [0, 1] or the options are invalid
AffordancesMap merge(const std::vector<AffordanceLayer>& layers, const AffordancesMapOptions& options);

/// "#rrggbb" ↔ Rgb.
/// @throw affmap::Error naming the text when it is not "#" and 6 hex digits
core::Rgb parse_colour(const std::string& text);
std::string to_string(core::Rgb colour);

}  // namespace affmap::engine::perception
