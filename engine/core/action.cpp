#include "engine/core/action.h"

#include "engine/core/error.h"

namespace affmap::core {

std::string_view to_string(Primitive primitive) {
  switch (primitive) {
    case Primitive::push: return "push";
    case Primitive::press: return "press";
    case Primitive::lift: return "lift";
  }
  return "push";
}

Primitive parse_primitive(std::string_view text) {
  if (text == "push") return Primitive::push;
  if (text == "press") return Primitive::press;
  if (text == "lift") return Primitive::lift;
  throw Error("primitive must be \"push\", \"press\" or \"lift\", got \"" + std::string(text) + "\"");
}

std::string_view to_string(Arm arm) {
  switch (arm) {
    case Arm::automatic: return "automatic";
    case Arm::left: return "left";
    case Arm::right: return "right";
  }
  return "automatic";
}

Arm parse_arm(std::string_view text) {
  if (text == "automatic") return Arm::automatic;
  if (text == "left") return Arm::left;
  if (text == "right") return Arm::right;
  throw Error("arm must be \"automatic\", \"left\" or \"right\", got \"" + std::string(text) + "\"");
}

std::string_view to_string(OutcomeStatus status) {
  switch (status) {
    case OutcomeStatus::executed: return "executed";
    case OutcomeStatus::unreachable: return "unreachable";
    case OutcomeStatus::failed: return "failed";
  }
  return "executed";
}

OutcomeStatus parse_outcome_status(std::string_view text) {
  if (text == "executed") return OutcomeStatus::executed;
  if (text == "unreachable") return OutcomeStatus::unreachable;
  if (text == "failed") return OutcomeStatus::failed;
  throw Error("outcome must be \"executed\", \"unreachable\" or \"failed\", got \"" +
              std::string(text) + "\"");
}

}  // namespace affmap::core
