#include "engine/perception/gripper_detector.h"

#include <cmath>
#include <sstream>

#include "engine/core/error.h"

namespace affmap::engine::perception {

void GripperOptions::validate() const {
  if (!(closed_opening > 0.0 && closed_opening <= 0.2)) {
    std::ostringstream out;
    out << "gripper detector option closed_opening must be in (0, 0.2] m, got " << closed_opening;
    throw Error(out.str());
  }
  if (!(max_shortfall > 0.0 && max_shortfall <= 0.5)) {
    std::ostringstream out;
    out << "gripper detector option max_shortfall must be in (0, 0.5] m, got " << max_shortfall;
    throw Error(out.str());
  }
}

bool lifted(double opening_after_closing, std::optional<double> shortfall, const GripperOptions& options) {
  options.validate();
  if (shortfall && !(std::isfinite(*shortfall) && *shortfall >= 0.0)) {
    std::ostringstream out;
    out << "lift shortfall must be a finite non-negative number of metres, got " << *shortfall;
    throw Error(out.str());
  }
  if (!std::isfinite(opening_after_closing) || opening_after_closing < 0.0) {
    std::ostringstream out;
    out << "gripper opening must be a finite non-negative number of metres, got " << opening_after_closing;
    throw Error(out.str());
  }
  return opening_after_closing > options.closed_opening && (!shortfall || *shortfall <= options.max_shortfall);
}

bool lifted(double opening_after_closing, const GripperOptions& options) {
  return lifted(opening_after_closing, std::nullopt, options);
}

}  // namespace affmap::engine::perception
