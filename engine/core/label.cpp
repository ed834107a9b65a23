#include "engine/core/label.h"

#include "engine/core/error.h"

namespace affmap::core {

std::string_view to_string(Label label) {
  return label == Label::effect ? "effect" : "no_effect";
}

Label label_from_int(long long value) {
  if (value == 0) return Label::no_effect;
  if (value == 1) return Label::effect;
  throw Error("label must be 0 (no effect) or 1 (effect), got " + std::to_string(value));
}

Label parse_label(std::string_view text) {
  if (text == "effect" || text == "1") return Label::effect;
  if (text == "no_effect" || text == "0") return Label::no_effect;
  throw Error("label must be 0, 1, \"effect\" or \"no_effect\", got \"" + std::string(text) + "\"");
}

std::string_view to_string(LabelSource source) {
  switch (source) {
    case LabelSource::detector: return "detector";
    case LabelSource::operator_: return "operator";
    case LabelSource::bootstrap: return "bootstrap";
  }
  return "detector";
}

LabelSource parse_label_source(std::string_view text) {
  if (text == "detector") return LabelSource::detector;
  if (text == "operator") return LabelSource::operator_;
  if (text == "bootstrap") return LabelSource::bootstrap;
  throw Error("label source must be \"detector\", \"operator\" or \"bootstrap\", got \"" +
              std::string(text) + "\"");
}

}  // namespace affmap::core
