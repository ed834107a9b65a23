#include "robot/sim/internal/thing.h"

#include <cmath>

namespace affmap::robot::sim::internal {
namespace {

Json triple(const Eigen::Vector3f& v, double (*round)(double)) {
  return Json::array({round(v.x()), round(v.y()), round(v.z())});
}

Eigen::Vector3f rounded(const Eigen::Vector3f& v, double (*round)(double)) {
  return {static_cast<float>(round(v.x())), static_cast<float>(round(v.y())), static_cast<float>(round(v.z()))};
}

Json colour(core::Rgb c) { return Json::array({int{c.r}, int{c.g}, int{c.b}}); }

}  // namespace

double metres(double v) {
  const double r = std::round(v * 1e4) / 1e4;
  return r == 0.0 ? 0.0 : r;  // no "-0.0" in the file
}

double degrees(double v) {
  const double r = std::round(v * 10.0) / 10.0;
  return r == 0.0 ? 0.0 : r;
}

Eigen::Matrix3f rotation_deg(const Eigen::Vector3f& rpy) {
  constexpr float k = 3.14159265358979f / 180.0f;
  return (Eigen::AngleAxisf(rpy.z() * k, Eigen::Vector3f::UnitZ()) *
          Eigen::AngleAxisf(rpy.y() * k, Eigen::Vector3f::UnitY()) *
          Eigen::AngleAxisf(rpy.x() * k, Eigen::Vector3f::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3f Thing::add(Json part, const Eigen::Vector3f& at, const Eigen::Vector3f& rpy, const Look& look) {
  const Eigen::Vector3f position = rounded(at, metres);
  const Eigen::Vector3f rotation = rounded(rpy, degrees);
  if (!position.isZero()) part["position"] = triple(position, metres);
  if (!rotation.isZero()) part["rotation"] = triple(rotation, degrees);
  part["colour"] = colour(look.colour);
  if (look.texture != Texture::none) part["texture"] = std::string(to_string(look.texture));
  if (look.role != PartRole::body) part["role"] = std::string(to_string(look.role));
  if (!look.collides) part["collides"] = false;
  if (!look.visible) part["visible"] = false;
  parts_.push_back(std::move(part));
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = position;
  pose.linear() = rotation_deg(rotation);
  return pose;
}

void Thing::extend(const Eigen::AlignedBox3f& box, const Look& look) {
  box_.extend(box);
  if (look.collides) felt_.extend(box);
}

void Thing::box(const Eigen::Vector3f& size, const Eigen::Vector3f& at, const Look& look,
                const Eigen::Vector3f& rpy) {
  const Eigen::Vector3f s = rounded(size, metres);
  extend(transformed_box(Shape::box(s), add(Json{{"shape", "box"}, {"size", triple(s, metres)}}, at, rpy, look)), look);
}

void Thing::cylinder(float radius, float height, const Eigen::Vector3f& at, const Look& look,
                     const Eigen::Vector3f& rpy) {
  const auto r = static_cast<float>(metres(radius)), h = static_cast<float>(metres(height));
  const Eigen::Isometry3f pose = add(Json{{"shape", "cylinder"}, {"radius", metres(r)}, {"height", metres(h)}}, at, rpy, look);
  extend(transformed_box(Shape::cylinder(r, h), pose), look);
}

void Thing::sphere(float radius, const Eigen::Vector3f& at, const Look& look) {
  const auto r = static_cast<float>(metres(radius));
  const Eigen::Isometry3f pose = add(Json{{"shape", "sphere"}, {"radius", metres(r)}}, at, Eigen::Vector3f::Zero(), look);
  extend(transformed_box(Shape::sphere(r), pose), look);
}

void Thing::capsule(float radius, float length, const Eigen::Vector3f& at, const Look& look,
                    const Eigen::Vector3f& rpy) {
  const auto r = static_cast<float>(metres(radius)), l = static_cast<float>(metres(length));
  const Eigen::Isometry3f pose = add(Json{{"shape", "capsule"}, {"radius", metres(r)}, {"length", metres(l)}}, at, rpy, look);
  extend(transformed_box(Shape::capsule(r, l), pose), look);
}

void Thing::bowl(float rim, float height, float base, float wall, const Look& look) {
  const auto r = static_cast<float>(metres(rim)), h = static_cast<float>(metres(height));
  Json part{{"shape", "bowl"}, {"radius", metres(r)}, {"height", metres(h)}, {"base_radius", metres(base)},
            {"wall", metres(wall)}};
  add(std::move(part), Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero(), look);
  // The walls' corners reach r / cos(π / 12) at the rim (12 segments).
  const float reach = 1.036f * r;
  extend(Eigen::AlignedBox3f(Eigen::Vector3f(-reach, -reach, 0.0f), Eigen::Vector3f(reach, reach, h)), look);
}

Placed::Placed(std::string name_, Thing thing_, const Eigen::Vector3f& position_, float yaw_, std::string on_)
    : name(std::move(name_)),
      thing(std::move(thing_)),
      position(static_cast<float>(metres(position_.x())), static_cast<float>(metres(position_.y())),
               static_cast<float>(metres(position_.z()))),
      yaw(static_cast<float>(degrees(yaw_))),
      on(std::move(on_)) {}

Eigen::Isometry3f Placed::pose() const {
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
  pose.translation() = position;
  pose.linear() = rotation_deg(Eigen::Vector3f(0.0f, 0.0f, yaw));
  return pose;
}

Eigen::AlignedBox3f Placed::world_box() const {
  const Eigen::AlignedBox3f& b = thing.box();
  const Eigen::Isometry3f p = pose();
  const Eigen::Vector3f reach = p.linear().cwiseAbs() * (0.5f * b.sizes());
  const Eigen::Vector3f centre = p * b.center();
  return {centre - reach, centre + reach};
}

Eigen::AlignedBox2f footprint(const Eigen::AlignedBox3f& local, const Eigen::Vector2f& position, float yaw) {
  const float a = yaw * 3.14159265358979f / 180.0f;
  Eigen::Matrix2f r;
  r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const Eigen::Vector2f half = 0.5f * local.sizes().head<2>();
  const Eigen::Vector2f reach = r.cwiseAbs() * half;
  const Eigen::Vector2f centre = position + r * local.center().head<2>();
  return {centre - reach, centre + reach};
}

void Thing::mass(double kg) { material_["mass"] = std::round(kg * 1000.0) / 1000.0; }
void Thing::density(double kg_per_m3) { material_["density"] = std::round(kg_per_m3); }
void Thing::friction(double mu) { material_["friction"] = std::round(mu * 100.0) / 100.0; }
void Thing::restitution(double e) { material_["restitution"] = std::round(e * 100.0) / 100.0; }

}  // namespace affmap::robot::sim::internal
