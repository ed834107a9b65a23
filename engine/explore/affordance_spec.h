#pragma once
/// @file
/// What one run explores: an affordance, the primitive that tests it, how its
/// effect is detected, what it requires, how it is drawn.

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/core/action.h"
#include "engine/core/image.h"

namespace affmap::engine::explore {

/// How the effect of an action is detected.
enum class DetectorKind {
  change,    ///< before/after clouds: did the target supervoxel move?
  screen,    ///< the status screen in the RGB image turned green
  gripper,   ///< the gripper did not close fully on a lift
  operator_  ///< a person answers effect / no effect
};
std::string_view to_string(DetectorKind kind);

/// How targets are chosen while the classifier lacks samples of a class.
enum class BootstrapChoice {
  uniform,  ///< every supervoxel equally likely
  required  ///< proportional to the relevance of the required affordances
};
std::string_view to_string(BootstrapChoice choice);

struct BootstrapRule {
  /// The bootstrap lasts until each class has at least this many samples;
  /// 0 disables it (push starts directly). Range [0, 1000].
  int min_per_class = 0;
  BootstrapChoice choice = BootstrapChoice::uniform;
  /// ...or until this many interactions were made, whichever comes first
  /// (0: no limit, the seed paper's rule). Where the effect is rare — button
  /// caps are 1–2 % of a table's supervoxels — uniform draws would take
  /// hundreds of interactions to find ten; the classifier's own choice
  /// (uncertainty × (1 − confidence)) then looks for what it does not know.
  /// Range [0, 100000].
  int max_interactions = 0;
};

struct AffordanceSpec {
  /// Identifier: lowercase letters, digits, '_' or '-', 1–32 characters.
  std::string name;
  core::Primitive primitive = core::Primitive::push;
  DetectorKind detector = DetectorKind::change;
  /// Names of the affordances this one requires (composite affordances: lift
  /// requires push). Their relevance multiplies this one's.
  std::vector<std::string> requires_;
  /// Display colour in affordances maps.
  core::Rgb colour{230, 25, 75};
  BootstrapRule bootstrap;

  /// @throw affmap::Error naming the field and value
  void validate() const;
};

/// {"name", "primitive", "detector", "requires", "colour": "#rrggbb", "bootstrap": {...}}
nlohmann::json to_json(const AffordanceSpec& spec);
/// @throw affmap::Error on a missing name, an unknown key, a wrong type or an
///        invalid value, naming the key ("affordance.<key>")
AffordanceSpec affordance_from_json(const nlohmann::json& json);

}  // namespace affmap::engine::explore
