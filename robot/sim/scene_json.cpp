#include "robot/sim/scene_json.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/core/options_json.h"

namespace affmap::robot::sim {
namespace {

using nlohmann::json;

using core::show;

/// Prefixes messages with where in the file the value is.
struct Where {
  std::string text;
  [[noreturn]] void fail(const std::string& what) const { throw Error(text + ": " + what); }
};

void reject_unknown(const json& j, const Where& at, const std::vector<std::string>& known) {
  if (!j.is_object()) at.fail("must be a JSON object");
  for (const auto& item : j.items()) {
    bool ok = false;
    for (const std::string& k : known) ok = ok || item.key() == k;
    if (!ok) at.fail("unknown key \"" + item.key() + "\"");
  }
}

const json& field(const json& j, const char* key, const Where& at) {
  if (!j.contains(key)) at.fail("missing field \"" + std::string(key) + "\"");
  return j.at(key);
}

double number(const json& j, const char* key, const Where& at) {
  const json& v = field(j, key, at);
  if (!v.is_number()) at.fail("\"" + std::string(key) + "\" must be a number");
  return v.get<double>();
}

double positive(const json& j, const char* key, const Where& at) {
  const double v = number(j, key, at);
  if (!(v > 0.0) || !std::isfinite(v)) {
    at.fail("\"" + std::string(key) + "\" must be positive, got " + show(v));
  }
  return v;
}

bool flag(const json& j, const char* key, const Where& at) {
  if (!j.contains(key)) return false;
  if (!j.at(key).is_boolean()) at.fail("\"" + std::string(key) + "\" must be true or false");
  return j.at(key).get<bool>();
}

Eigen::VectorXf numbers(const json& j, const char* key, int n, const Where& at) {
  const json& v = field(j, key, at);
  if (!v.is_array() || static_cast<int>(v.size()) != n) {
    at.fail("\"" + std::string(key) + "\" must be an array of " + std::to_string(n) + " numbers");
  }
  Eigen::VectorXf out(n);
  for (int i = 0; i < n; ++i) {
    if (!v[i].is_number()) at.fail("\"" + std::string(key) + "\" must hold numbers");
    out[i] = v[i].get<float>();
    if (!std::isfinite(out[i])) at.fail("\"" + std::string(key) + "\" must be finite");
  }
  return out;
}

core::Rgb colour(const json& j, const char* key, const Where& at) {
  const Eigen::VectorXf c = numbers(j, key, 3, at);
  for (int i = 0; i < 3; ++i) {
    if (c[i] < 0.0f || c[i] > 255.0f) {
      at.fail("\"" + std::string(key) + "\" values must be in [0, 255], got " + show(c[i]));
    }
  }
  return {static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
          static_cast<std::uint8_t>(c[2])};
}

Eigen::Matrix3f rotation_deg(const Eigen::Vector3f& rpy) {
  constexpr float k = 3.14159265358979f / 180.0f;
  return (Eigen::AngleAxisf(rpy.z() * k, Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(rpy.y() * k, Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(rpy.x() * k, Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

/// The keys every part may have, plus those of its shape.
std::vector<std::string> part_keys(std::initializer_list<const char*> shape_keys) {
  std::vector<std::string> keys = {"shape", "position", "rotation", "colour", "texture", "role", "collides",
                                   "visible"};
  keys.insert(keys.end(), shape_keys.begin(), shape_keys.end());
  return keys;
}

Shape shape_of(const json& j, const Where& at) {
  const json& kind = field(j, "shape", at);
  if (!kind.is_string()) at.fail("\"shape\" must be a string");
  const std::string name = kind.get<std::string>();
  if (name == "box") {
    reject_unknown(j, at, part_keys({"size"}));
    const Eigen::Vector3f size = numbers(j, "size", 3, at);
    for (int i = 0; i < 3; ++i) {
      if (!(size[i] > 0.0f)) at.fail("\"size\" must be positive, got " + show(size[i]));
    }
    return Shape::box(size);
  }
  if (name == "cylinder") {
    reject_unknown(j, at, part_keys({"radius", "height"}));
    return Shape::cylinder(static_cast<float>(positive(j, "radius", at)),
                           static_cast<float>(positive(j, "height", at)));
  }
  if (name == "sphere") {
    reject_unknown(j, at, part_keys({"radius"}));
    return Shape::sphere(static_cast<float>(positive(j, "radius", at)));
  }
  if (name == "capsule") {
    reject_unknown(j, at, part_keys({"radius", "length"}));
    return Shape::capsule(static_cast<float>(positive(j, "radius", at)), static_cast<float>(positive(j, "length", at)));
  }
  at.fail("unknown shape \"" + name + "\" (box, cylinder, sphere, capsule or bowl)");
}

double number_or(const json& j, const char* key, double fallback, const Where& at) {
  return j.contains(key) ? number(j, key, at) : fallback;
}

/// A bowl: an open vessel of `segments` slanted walls around a base disc,
/// its frame at the centre of its bottom, z up. The outer wall runs from
/// base_radius at the bottom to radius at the rim, `height` above. Each wall
/// is a box the camera sees and, along its middle, a capsule the physics
/// uses (collision proxies: cheap, rounded contacts between nested bowls).
std::vector<Part> bowl_parts(const json& j, const Part& like, const Where& at) {
  reject_unknown(j, at, part_keys({"radius", "base_radius", "height", "wall", "segments"}));
  const double rim = positive(j, "radius", at);
  const double height = positive(j, "height", at);
  const double base = number_or(j, "base_radius", 0.6 * rim, at);
  const double wall = number_or(j, "wall", 0.005, at);
  const double segments = number_or(j, "segments", 12, at);
  if (!(base > wall && base <= rim)) {
    at.fail("\"base_radius\" must be above \"wall\" and at most \"radius\", got " + show(base));
  }
  if (!(wall >= 0.001 && wall < 0.5 * height)) at.fail("\"wall\" must be in [0.001, height / 2), got " + show(wall));
  if (!(segments >= 6 && segments <= 32) || segments != std::floor(segments)) {
    at.fail("\"segments\" must be a whole number in [6, 32], got " + show(segments));
  }
  const int n = static_cast<int>(segments);
  constexpr double kPi = 3.14159265358979323846;
  const double slant = std::atan2(rim - base, height);  // from vertical
  const double length = std::hypot(rim - base, height) * (1.0 - 0.0015 / height);
  // Tangential width: the chord at the rim, so neighbouring walls close.
  const double width = 2.0 * rim * std::tan(kPi / n);
  const Eigen::Vector2d outward(std::cos(slant), -std::sin(slant));  // (r, z) normal of the wall
  // The walls start just above the bottom: the floor alone stands on the
  // table (walls resting on it too would make a dozen contacts for nothing).
  const double lift = 0.0015;
  const double mid_z = lift + 0.5 * (height - lift);
  const Eigen::Vector2d middle = Eigen::Vector2d(base + (rim - base) * mid_z / height, mid_z) - 0.5 * wall * outward;
  std::vector<Part> parts;
  // The floor the camera sees, and the square plate inside it that the
  // physics uses (a box meets the table and the capsules without the
  // general convex collision a cylinder needs).
  Part floor = like;
  floor.shape = Shape::cylinder(static_cast<float>(base), static_cast<float>(wall));
  floor.pose = like.pose * Eigen::Translation3f(0.0f, 0.0f, static_cast<float>(0.5 * wall));
  floor.collides = false;
  parts.push_back(floor);
  Part plate = floor;
  const auto side_length = static_cast<float>(std::sqrt(2.0) * base);
  plate.shape = Shape::box(Eigen::Vector3f(side_length, side_length, static_cast<float>(wall)));
  plate.visible = false;
  plate.collides = like.collides;
  parts.push_back(plate);
  for (int k = 0; k < n; ++k) {
    const double phi = 2.0 * kPi * k / n;
    const Eigen::Isometry3f along = Eigen::Translation3f(static_cast<float>(middle.x() * std::cos(phi)),
                                                         static_cast<float>(middle.x() * std::sin(phi)),
                                                         static_cast<float>(middle.y())) *
                                    Eigen::AngleAxisf(static_cast<float>(phi), Eigen::Vector3f::UnitZ()) *
                                    Eigen::AngleAxisf(static_cast<float>(slant), Eigen::Vector3f::UnitY());
    // The wall the camera sees…
    Part side = like;
    side.shape = Shape::box(Eigen::Vector3f(static_cast<float>(wall), static_cast<float>(width),
                                            static_cast<float>(length)));
    side.pose = like.pose * along;
    side.collides = false;
    parts.push_back(side);
    // …and the capsule along its middle that the physics uses.
    Part proxy = like;
    proxy.shape = Shape::capsule(static_cast<float>(0.5 * wall), static_cast<float>(length - wall));
    proxy.pose = like.pose * along;
    proxy.visible = false;
    proxy.collides = like.collides;
    parts.push_back(proxy);
  }
  return parts;
}

template <typename Enum>
Enum choice(const json& j, const char* key, Enum fallback,
            std::initializer_list<std::pair<const char*, Enum>> options, const Where& at) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  std::string list;
  for (const auto& [text, value] : options) {
    if (v.is_string() && v.get<std::string>() == text) return value;
    list += (list.empty() ? "" : ", ") + std::string(text);
  }
  at.fail("\"" + std::string(key) + "\" must be one of " + list + ", got " + v.dump());
}

/// The parts one JSON part stands for: itself, or a bowl's walls and floor.
std::vector<Part> parts_of(const json& j, const Where& at) {
  Part part;
  const bool bowl = j.is_object() && j.contains("shape") && j.at("shape") == "bowl";
  if (!bowl) part.shape = shape_of(j, at);
  part.pose = Eigen::Isometry3f::Identity();
  if (j.contains("position")) part.pose.translation() = numbers(j, "position", 3, at);
  if (j.contains("rotation")) part.pose.linear() = rotation_deg(numbers(j, "rotation", 3, at));
  part.colour = colour(j, "colour", at);
  part.texture = choice(j, "texture", Texture::none,
                        {{"none", Texture::none}, {"wood", Texture::wood},
                         {"speckle", Texture::speckle}}, at);
  part.role = choice(j, "role", PartRole::body,
                     {{"body", PartRole::body}, {"cap", PartRole::cap},
                      {"status", PartRole::status}}, at);
  if (j.contains("collides")) part.collides = flag(j, "collides", at);
  if (j.contains("visible")) part.visible = flag(j, "visible", at);
  if (!part.visible && !part.collides) at.fail("a part that is not visible must collide");
  if (!bowl) return {part};
  if (part.role != PartRole::body) at.fail("a bowl can only be a body part");
  return bowl_parts(j, part, at);
}

Material material_of(const json& j, const Where& at) {
  Material m;
  m.mass = number_or(j, "mass", m.mass, at);
  m.density = number_or(j, "density", m.density, at);
  m.friction = number_or(j, "friction", m.friction, at);
  m.restitution = number_or(j, "restitution", m.restitution, at);
  if (j.contains("mass") && !(m.mass > 0.0 && m.mass <= 1000.0)) at.fail("\"mass\" must be in (0, 1000] kg, got " + show(m.mass));
  if (!(m.density > 0.0 && m.density <= 20000.0)) at.fail("\"density\" must be in (0, 20000] kg/m³, got " + show(m.density));
  if (!(m.friction > 0.0 && m.friction <= 2.0)) at.fail("\"friction\" must be in (0, 2], got " + show(m.friction));
  if (!(m.restitution >= 0.0 && m.restitution <= 0.9)) at.fail("\"restitution\" must be in [0, 0.9], got " + show(m.restitution));
  return m;
}

SceneObject object_of(const json& j, std::size_t index, std::string* on) {
  Where at{"object " + std::to_string(index)};
  if (!j.is_object()) at.fail("must be a JSON object");
  const json& name = field(j, "name", at);
  if (!name.is_string() || name.get<std::string>().empty()) at.fail("\"name\" must be a non-empty string");
  SceneObject object;
  object.name = name.get<std::string>();
  at.text = "object \"" + object.name + "\"";
  for (const char* gone : {"pushable", "liftable"}) {
    if (j.contains(gone)) {
      at.fail("\"" + std::string(gone) + "\" is not a scene field: what an object affords is what the physics "
              "does when the robot acts on it (give it a \"mass\" or \"density\", a \"friction\")");
    }
  }
  reject_unknown(j, at, {"name", "position", "yaw", "fixed", "on", "parts", "mass", "density", "friction",
                         "restitution"});
  object.pose.translation() = numbers(j, "position", 3, at);
  const float yaw = j.contains("yaw") ? static_cast<float>(number(j, "yaw", at)) : 0.0f;
  object.pose.linear() = rotation_deg(Eigen::Vector3f(0.0f, 0.0f, yaw));
  object.fixed = flag(j, "fixed", at);
  object.material = material_of(j, at);
  if (object.fixed && (j.contains("mass") || j.contains("density"))) {
    at.fail("a fixed object has no \"mass\" or \"density\": it never moves");
  }
  if (j.contains("on")) {
    if (!j.at("on").is_string()) at.fail("\"on\" must be an object's name");
    *on = j.at("on").get<std::string>();
  }
  const json& parts = field(j, "parts", at);
  if (!parts.is_array() || parts.empty()) at.fail("\"parts\" must be a non-empty array");
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const Where where{at.text + ": part " + std::to_string(p)};
    for (Part& part : parts_of(parts[p], where)) {
      if (part.role != PartRole::body && !object.fixed) {
        where.fail("a \"" + std::string(to_string(part.role)) + "\" part belongs to a fixed object (a panel, a screen)");
      }
      object.parts.push_back(std::move(part));
    }
  }
  bool collides = false, visible = false;
  for (const Part& part : object.parts) collides = collides || part.collides, visible = visible || part.visible;
  if (!collides) at.fail("at least one part must collide (\"collides\": true)");
  if (!visible) at.fail("at least one part must be visible (\"visible\": true)");
  return object;
}

/// The object whose top is at the base of object i, under its base centre.
int support_below(const Scene& scene, std::size_t i) {
  const Eigen::Vector3f base = scene.objects[i].pose.translation();
  int best = -1;
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    if (j == i) continue;
    const Eigen::AlignedBox3f box = scene.objects[j].world_box();
    const bool under = base.x() >= box.min().x() && base.x() <= box.max().x() &&
                       base.y() >= box.min().y() && base.y() <= box.max().y();
    if (under && std::abs(box.max().z() - base.z()) <= 0.005f) best = static_cast<int>(j);
  }
  return best;
}

void resolve_supports(Scene& scene, const std::vector<std::string>& on) {
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    SceneObject& object = scene.objects[i];
    if (!on[i].empty()) {
      object.support = scene.find(on[i]);
      if (object.support < 0 || object.support == static_cast<int>(i)) {
        throw Error("object \"" + object.name + "\": \"on\" names no other object: \"" + on[i] + "\"");
      }
    } else if (!object.fixed) {
      object.support = support_below(scene, i);
      if (object.support < 0) {
        throw Error("object \"" + object.name + "\": \"position\" z = " +
                    show(object.pose.translation().z()) +
                    " rests on nothing; put it on a surface or declare \"on\"");
      }
    }
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.rests_on(static_cast<int>(i), static_cast<int>(i))) {
      throw Error("object \"" + scene.objects[i].name + "\": \"on\" makes a cycle");
    }
  }
}

void read_options(const json& j, Scene& scene) {
  if (j.contains("screen")) {
    const Where at{"screen"};
    const json& s = j.at("screen");
    reject_unknown(s, at, {"idle", "active", "active_seconds"});
    if (s.contains("idle")) scene.screen.idle = colour(s, "idle", at);
    if (s.contains("active")) scene.screen.active = colour(s, "active", at);
    if (s.contains("active_seconds")) scene.screen.active_seconds = positive(s, "active_seconds", at);
  }
  if (j.contains("workspace")) {
    const Where at{"workspace"};
    const json& w = j.at("workspace");
    reject_unknown(w, at, {"min", "max"});
    scene.workspace.min = numbers(w, "min", 2, at);
    scene.workspace.max = numbers(w, "max", 2, at);
    if (!(scene.workspace.min.array() < scene.workspace.max.array()).all()) {
      at.fail("\"min\" must be below \"max\" on x and y");
    }
  }
  scene.reset_policy = choice(j, "reset", ResetPolicy::random_free,
                              {{"random_free", ResetPolicy::random_free},
                               {"leave", ResetPolicy::leave}}, Where{"scene"});
}

}  // namespace

Scene scene_from_json(const json& j) {
  reject_unknown(j, Where{"scene"}, {"name", "screen", "workspace", "reset", "objects"});
  Scene scene;
  scene.name = j.value("name", std::string("unnamed"));
  read_options(j, scene);
  const json& objects = field(j, "objects", Where{"scene"});
  if (!objects.is_array() || objects.empty()) throw Error("scene: \"objects\" must be a non-empty array");
  std::vector<std::string> on(objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    scene.objects.push_back(object_of(objects[i], i, &on[i]));
    if (scene.find(scene.objects.back().name) != static_cast<int>(i)) {
      throw Error("object \"" + scene.objects.back().name + "\": \"name\" is used twice");
    }
  }
  resolve_supports(scene, on);
  scene.check_no_overlap();
  return scene;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read scene file " + path);
  json j;
  try {
    in >> j;
  } catch (const json::parse_error& e) {
    throw Error("scene file " + path + " is not valid JSON: " + e.what());
  }
  try {
    return scene_from_json(j);
  } catch (const Error& e) {
    throw Error("scene file " + path + ": " + e.what());
  }
}

std::string scene_path(const std::string& name) {
  if (const char* dir = std::getenv("AFFMAP_SCENES")) return std::string(dir) + "/" + name + ".json";
  return std::string(AFFMAP_SCENES_DIR) + "/" + name + ".json";
}

bool is_scene_file(const std::string& scene) {
  return scene.find('/') != std::string::npos ||
         (scene.size() > 5 && scene.compare(scene.size() - 5, 5, ".json") == 0);
}

std::string scene_file(const std::string& scene) {
  return is_scene_file(scene) ? scene : scene_path(scene);
}

}  // namespace affmap::robot::sim
