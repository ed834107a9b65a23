#include "robot/sim/shape.h"

#include <algorithm>
#include <cmath>

namespace affmap::robot::sim {
namespace {

float box_hit(const Eigen::Vector3f& h, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
              float t_min) {
  float t0 = -Shape::kMiss;
  float t1 = Shape::kMiss;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12f) {
      if (std::abs(o[i]) > h[i]) return Shape::kMiss;
      continue;
    }
    const float inv = 1.0f / d[i];
    float a = (-h[i] - o[i]) * inv;
    float b = (h[i] - o[i]) * inv;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return Shape::kMiss;
  }
  if (t0 > t_min) return t0;
  return t1 > t_min ? t1 : Shape::kMiss;
}

/// The nearest hit beyond t_min of the side of a cylinder of radius r along
/// local z, between z = −hz and hz; +inf when missed.
float side_hit(float r, float hz, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) {
  float best = Shape::kMiss;
  const float a = d.x() * d.x() + d.y() * d.y();
  if (a <= 1e-12f) return best;
  const float b = o.x() * d.x() + o.y() * d.y();
  const float c = o.x() * o.x() + o.y() * o.y() - r * r;
  const float disc = b * b - a * c;
  if (disc < 0.0f) return best;
  const float s = std::sqrt(disc);
  for (const float t : {(-b - s) / a, (-b + s) / a}) {
    if (t > t_min && t < best && std::abs(o.z() + t * d.z()) <= hz) best = t;
  }
  return best;
}

float cylinder_hit(const Eigen::Vector3f& h, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                   float t_min) {
  const float r = h.x();
  const float hz = h.z();
  float best = side_hit(r, hz, o, d, t_min);
  if (std::abs(d.z()) > 1e-12f) {
    for (const float zc : {-hz, hz}) {
      const float t = (zc - o.z()) / d.z();
      if (t <= t_min || t >= best) continue;
      const float x = o.x() + t * d.x();
      const float y = o.y() + t * d.y();
      if (x * x + y * y <= r * r) best = t;
    }
  }
  return best;
}

float sphere_hit(float r, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) {
  const float a = d.squaredNorm();
  const float b = o.dot(d);
  const float c = o.squaredNorm() - r * r;
  const float disc = b * b - a * c;
  if (disc < 0.0f) return Shape::kMiss;
  const float s = std::sqrt(disc);
  const float t0 = (-b - s) / a;
  if (t0 > t_min) return t0;
  const float t1 = (-b + s) / a;
  return t1 > t_min ? t1 : Shape::kMiss;
}

float capsule_hit(const Eigen::Vector3f& h, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min) {
  const float r = h.x();
  const float hl = h.z() - h.x();
  // The side, between the segment's ends, then the ends: two spheres.
  float best = side_hit(r, hl, o, d, t_min);
  for (const float zc : {-hl, hl}) {
    const float t = sphere_hit(r, o - Eigen::Vector3f(0.0f, 0.0f, zc), d, t_min);
    if (t < best) best = t;
  }
  return best;
}

}  // namespace

std::string_view to_string(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::box: return "box";
    case ShapeKind::cylinder: return "cylinder";
    case ShapeKind::sphere: return "sphere";
    case ShapeKind::capsule: return "capsule";
  }
  return "box";
}

Shape Shape::box(const Eigen::Vector3f& size) { return Shape(ShapeKind::box, 0.5f * size); }

Shape Shape::cylinder(float radius, float height) {
  return Shape(ShapeKind::cylinder, Eigen::Vector3f(radius, radius, 0.5f * height));
}

Shape Shape::sphere(float radius) {
  return Shape(ShapeKind::sphere, Eigen::Vector3f(radius, radius, radius));
}

Shape Shape::capsule(float radius, float length) {
  return Shape(ShapeKind::capsule, Eigen::Vector3f(radius, radius, 0.5f * length + radius));
}

float Shape::intersect(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                       float t_min) const {
  switch (kind_) {
    case ShapeKind::box: return box_hit(half_, origin, direction, t_min);
    case ShapeKind::cylinder: return cylinder_hit(half_, origin, direction, t_min);
    case ShapeKind::sphere: return sphere_hit(half_.x(), origin, direction, t_min);
    case ShapeKind::capsule: return capsule_hit(half_, origin, direction, t_min);
  }
  return kMiss;
}

Eigen::Vector3f Shape::normal_at(const Eigen::Vector3f& p) const {
  switch (kind_) {
    case ShapeKind::box: {
      // The face the point is on (or nearest outside of): the largest |p| − h.
      Eigen::Vector3f::Index axis = 0;
      (p.cwiseAbs() - half_).maxCoeff(&axis);
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = p[axis] >= 0.0f ? 1.0f : -1.0f;
      return n;
    }
    case ShapeKind::cylinder: {
      const float radial = std::sqrt(p.x() * p.x() + p.y() * p.y());
      const float side_gap = std::abs(radial - half_.x());
      const float cap_gap = std::abs(std::abs(p.z()) - half_.z());
      if (cap_gap < side_gap || radial < 1e-9f) {
        return Eigen::Vector3f(0.0f, 0.0f, p.z() >= 0.0f ? 1.0f : -1.0f);
      }
      return Eigen::Vector3f(p.x() / radial, p.y() / radial, 0.0f);
    }
    case ShapeKind::sphere: {
      const float n = p.norm();
      return n > 1e-9f ? Eigen::Vector3f(p / n) : Eigen::Vector3f::UnitZ();
    }
    case ShapeKind::capsule: {
      const float hl = half_.z() - half_.x();
      const Eigen::Vector3f q = p - Eigen::Vector3f(0.0f, 0.0f, std::clamp(p.z(), -hl, hl));
      const float n = q.norm();
      return n > 1e-9f ? Eigen::Vector3f(q / n) : Eigen::Vector3f::UnitX();
    }
  }
  return Eigen::Vector3f::UnitZ();
}

float Shape::signed_distance(const Eigen::Vector3f& p) const {
  switch (kind_) {
    case ShapeKind::box: {
      const Eigen::Vector3f q = p.cwiseAbs() - half_;
      return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f);
    }
    case ShapeKind::cylinder: {
      const Eigen::Vector2f q(std::sqrt(p.x() * p.x() + p.y() * p.y()) - half_.x(), std::abs(p.z()) - half_.z());
      return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f);
    }
    case ShapeKind::sphere: return p.norm() - half_.x();
    case ShapeKind::capsule: {
      const float hl = half_.z() - half_.x();
      return (p - Eigen::Vector3f(0.0f, 0.0f, std::clamp(p.z(), -hl, hl))).norm() - half_.x();
    }
  }
  return kMiss;
}

}  // namespace affmap::robot::sim
