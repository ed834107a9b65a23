#include "robot/sim/internal/scene_text.h"

#include <sstream>

namespace affmap::robot::sim::internal {
namespace {

/// JSON on one line, ", " and ": " between items as in the hand-made files.
void write_inline(std::ostringstream& out, const Json& j) {
  if (j.is_object()) {
    out << '{';
    bool first = true;
    for (const auto& item : j.items()) {
      out << (first ? "" : ", ") << Json(item.key()).dump() << ": ";
      write_inline(out, item.value());
      first = false;
    }
    out << '}';
  } else if (j.is_array()) {
    out << '[';
    for (std::size_t i = 0; i < j.size(); ++i) {
      out << (i ? ", " : "");
      write_inline(out, j[i]);
    }
    out << ']';
  } else {
    out << j.dump();
  }
}

std::string inline_json(const Json& j) {
  std::ostringstream out;
  write_inline(out, j);
  return out.str();
}

/// The object's entry without its parts.
Json head(const Placed& p) {
  Json j;
  j["name"] = p.name;
  if (p.thing.fixed()) j["fixed"] = true;
  j["position"] = Json::array({metres(p.position.x()), metres(p.position.y()), metres(p.position.z())});
  if (p.yaw != 0.0f) j["yaw"] = degrees(p.yaw);
  if (!p.on.empty()) j["on"] = p.on;
  for (const auto& item : p.thing.material().items()) j[item.key()] = item.value();
  return j;
}

}  // namespace

std::string scene_text(const std::string& name, const Eigen::AlignedBox2f& workspace,
                       const std::vector<Placed>& objects) {
  std::ostringstream out;
  const Json ws{{"min", Json::array({metres(workspace.min().x()), metres(workspace.min().y())})},
                {"max", Json::array({metres(workspace.max().x()), metres(workspace.max().y())})}};
  out << "{\n  \"name\": " << Json(name).dump() << ",\n"
      << "  \"screen\": {\"idle\": [210, 30, 30], \"active\": [30, 200, 60], \"active_seconds\": 5.0},\n"
      << "  \"workspace\": " << inline_json(ws) << ",\n"
      << "  \"reset\": \"random_free\",\n"
      << "  \"objects\": [\n";
  for (std::size_t i = 0; i < objects.size(); ++i) {
    std::string entry = inline_json(head(objects[i]));
    entry.pop_back();  // the closing brace: the parts follow
    out << "    " << entry << ", \"parts\": [\n";
    const Json& parts = objects[i].thing.parts();
    for (std::size_t p = 0; p < parts.size(); ++p) {
      out << "      " << inline_json(parts[p]) << (p + 1 < parts.size() ? ",\n" : "\n");
    }
    out << "    ]}" << (i + 1 < objects.size() ? ",\n" : "\n");
  }
  out << "  ]\n}\n";
  return out.str();
}

}  // namespace affmap::robot::sim::internal
