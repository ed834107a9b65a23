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
}

bool lifted(double opening_after_closing, const GripperOptions& options) {
  options.validate();
  if (!std::isfinite(opening_after_closing) || opening_after_closing < 0.0) {
    std::ostringstream out;
    out << "gripper opening must be a finite non-negative number of metres, got " << opening_after_closing;
    throw Error(out.str());
  }
  return opening_after_closing > options.closed_opening;
}

}  // namespace affmap::engine::perception
