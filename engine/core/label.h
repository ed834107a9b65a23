#pragma once
/// @file
/// The outcome class of a sample: did the action produce its effect?

#include <string>
#include <string_view>

namespace affmap::core {

/// The two classes of the classifier: effect (e) and no effect (ē).
/// The integer values are those of files and the database (1 / 0).
enum class Label : int { no_effect = 0, effect = 1 };

/// The other class.
constexpr Label opposite(Label label) {
  return label == Label::effect ? Label::no_effect : Label::effect;
}

/// 0 or 1, as stored.
constexpr int to_int(Label label) { return static_cast<int>(label); }

/// "effect" / "no_effect".
std::string_view to_string(Label label);

/// @param value 0 or 1
/// @throw affmap::Error naming the value when it is anything else
Label label_from_int(long long value);

/// @param text "effect", "no_effect", "1" or "0"
/// @throw affmap::Error naming the text otherwise
Label parse_label(std::string_view text);

/// Where a sample's label came from.
enum class LabelSource : int { detector = 0, operator_ = 1, bootstrap = 2 };

/// "detector" / "operator" / "bootstrap".
std::string_view to_string(LabelSource source);

/// @throw affmap::Error naming the text when it is not one of the names above
LabelSource parse_label_source(std::string_view text);

}  // namespace affmap::core
