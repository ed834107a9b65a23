#include "robot/sim/mjcf.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Geometry>

namespace affmap::robot::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;
/// Nominal masses of the end effectors (kg): what their servos' damping is
/// tuned for (critical damping of the servo on that mass).
constexpr double kPusherMass = 0.4;
constexpr double kPalmMass = 0.2;
constexpr double kFingerMass = 0.1;
/// Contact time constant (s): stiffer than MuJoCo's default 0.02 so that
/// light objects do not sink visibly into what they rest on, and at least
/// twice the largest timestep.
constexpr double kContactTime = 0.02;

std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", std::abs(v) < 1e-12 ? 0.0 : v);
  return text;
}

std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

std::string quat(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string pose_attributes(const Eigen::Isometry3f& pose) {
  const Eigen::Isometry3d p = pose.cast<double>();
  return "pos=\"" + vec(p.translation()) + "\" quat=\"" + quat(p.linear()) + "\"";
}

std::string shape_attributes(const Shape& shape) {
  const Eigen::Vector3d h = shape.half_extents().cast<double>();
  switch (shape.kind()) {
    case ShapeKind::box: return "type=\"box\" size=\"" + vec(h) + "\"";
    case ShapeKind::cylinder: return "type=\"cylinder\" size=\"" + num(h.x()) + " " + num(h.z()) + "\"";
    case ShapeKind::sphere: return "type=\"sphere\" size=\"" + num(h.x()) + "\"";
    case ShapeKind::capsule: return "type=\"capsule\" size=\"" + num(h.x()) + " " + num(h.z() - h.x()) + "\"";
  }
  return "";
}

/// MuJoCo's soft contact: solref = (time constant, damping ratio). A damping
/// ratio ζ < 1 lets a contact bounce with restitution e = exp(−ζπ/√(1−ζ²)),
/// so ζ = −ln e / √(π² + ln² e); e = 0 is critically damped.
double damping_ratio(double restitution) {
  if (restitution <= 1e-6) return 1.0;
  const double l = std::log(restitution);
  return -l / std::sqrt(kPi * kPi + l * l);
}

std::string contact_attributes(const Material& m, bool collides) {
  if (!collides) return "contype=\"0\" conaffinity=\"0\"";
  return "friction=\"" + num(m.friction) + " 0.005 0.0001\" solref=\"" + num(kContactTime) + " " +
         num(damping_ratio(m.restitution)) + "\"";
}

double object_volume(const SceneObject& object) {
  double v = 0.0;
  for (const Part& part : object.parts) v += volume(part.shape);
  return v;
}

void fixed_object(std::ostringstream& out, const SceneObject& object, std::size_t i,
                  const PhysicsOptions& options, bool caps_move) {
  for (std::size_t p = 0; p < object.parts.size(); ++p) {
    const Part& part = object.parts[p];
    if (part.role == PartRole::cap && caps_move) continue;
    const Eigen::Vector3f h = part.shape.half_extents();
    if (is_floor(object, p)) {
      // A floor: the plane of its top face (convex collision against a box
      // metres wide loses precision; a plane is exact and cheap).
      const Eigen::Isometry3f pose = object.part_pose(p);
      const Eigen::Vector3d top = (pose * Eigen::Vector3f(0.0f, 0.0f, h.z())).cast<double>();
      out << "    <geom name=\"fixed_" << i << "_" << p << "\" type=\"plane\" size=\"" << num(h.x()) << " "
          << num(h.y()) << " 0.01\" pos=\"" << vec(top) << "\" " << contact_attributes(object.material, part.collides)
          << "/>\n";
      continue;
    }
    out << "    <geom name=\"fixed_" << i << "_" << p << "\" " << shape_attributes(part.shape) << " "
        << pose_attributes(object.part_pose(p)) << " " << contact_attributes(object.material, part.collides)
        << "/>\n";
  }
  for (std::size_t p = 0; p < object.parts.size() && caps_move; ++p) {
    const Part& part = object.parts[p];
    if (part.role != PartRole::cap) continue;
    const std::string name = cap_name(i, p);
    // Critically damped on the cap's own mass would be ~0.1 N·s/m; a button
    // is damped more than that (it does not ring).
    out << "    <body name=\"" << name << "\" " << pose_attributes(object.part_pose(p)) << ">\n"
        << "      <joint name=\"" << name << "\" type=\"slide\" axis=\"" << vec(cap_axis(object, p).cast<double>())
        << "\" limited=\"true\" range=\"0 " << num(options.button_travel) << "\" stiffness=\""
        << num(options.button_stiffness) << "\" springref=\"0\" damping=\"2\"/>\n"
        << "      <geom name=\"" << name << "\" " << shape_attributes(part.shape) << " density=\"600\" "
        << contact_attributes(object.material, true) << "/>\n"
        << "    </body>\n";
  }
}

void movable_object(std::ostringstream& out, const SceneObject& object, std::size_t i) {
  const double density =
      object.material.mass > 0.0 ? object.material.mass / object_volume(object) : object.material.density;
  const std::string name = object_body_name(i);
  out << "    <body name=\"" << name << "\" " << pose_attributes(object.pose) << ">\n"
      << "      <freejoint name=\"" << name << "\"/>\n";
  for (std::size_t p = 0; p < object.parts.size(); ++p) {
    const Part& part = object.parts[p];
    out << "      <geom name=\"" << name << "_" << p << "\" " << shape_attributes(part.shape) << " "
        << pose_attributes(part.pose) << " density=\"" << num(density) << "\" "
        << contact_attributes(object.material, part.collides) << "/>\n";
  }
  out << "    </body>\n";
}

/// Three slide joints along the world axes, critically damped for `mass`.
void slides(std::ostringstream& out, const char* const names[3], double mass, double stiffness) {
  const char* axes[3] = {"1 0 0", "0 1 0", "0 0 1"};
  const double damping = 2.0 * std::sqrt(stiffness * mass);
  for (int k = 0; k < 3; ++k) {
    out << "      <joint name=\"" << names[k] << "\" type=\"slide\" axis=\"" << axes[k] << "\" damping=\""
        << num(damping) << "\"/>\n";
  }
}

void effectors(std::ostringstream& out, const PhysicsOptions& o, const ModelSubset& subset) {
  const std::string pad = "friction=\"" + num(o.finger_friction) + " 0.005 0.0001\"";
  if (subset.pusher) {
    out << "    <body name=\"" << kPusher << "\" pos=\"" << vec(pusher_park()) << "\">\n";
    slides(out, kPusherJoints, kPusherMass, o.servo_stiffness);
    // The fingertip: a sphere at the body's origin, the finger rising from it.
    out << "      <geom name=\"pusher_tip\" type=\"capsule\" fromto=\"0 0 0 0 0 " << num(kPusherLength) << "\" size=\""
        << num(o.tip_radius) << "\" mass=\"" << num(kPusherMass) << "\" friction=\"0.3 0.005 0.0001\"/>\n"
        << "    </body>\n";
  }
  if (!subset.gripper) return;
  // The gripper's origin is between its fingertips; the fingers rise from it
  // to the palm. Finger joint q: distance of the finger's inner face from
  // the gripper's centre plane, so the opening is q_left + q_right.
  const double half_open = 0.5 * o.gripper_max_opening;
  const double t = kFingerThickness;
  const double l = kFingerLength;
  const double gripper_mass = kPalmMass + 2.0 * kFingerMass;
  out << "    <body name=\"" << kGripper << "\" pos=\"" << vec(gripper_park()) << "\">\n";
  slides(out, kGripperJoints, gripper_mass, o.servo_stiffness);
  out << "      <joint name=\"" << kGripperJoints[3] << "\" type=\"hinge\" axis=\"0 0 1\" damping=\"0.3\"/>\n"
      << "      <geom name=\"palm\" type=\"box\" size=\"0.02 " << num(half_open + t + 0.005) << " 0.015\" pos=\"0 0 "
      << num(l + 0.015) << "\" mass=\"" << num(kPalmMass) << "\"/>\n";
  const double finger_damping = 2.0 * std::sqrt(5000.0 * 2.0 * kFingerMass);
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    out << "      <body name=\"" << kFingerJoints[side] << "\">\n"
        << "        <joint name=\"" << kFingerJoints[side] << "\" type=\"slide\" axis=\"0 " << num(s)
        << " 0\" limited=\"true\" range=\"0 " << num(half_open) << "\" damping=\"" << num(finger_damping) << "\"/>\n"
        << "        <geom name=\"" << kFingerJoints[side] << "\" type=\"box\" size=\"0.01 " << num(0.5 * t) << " "
        << num(0.5 * l) << "\" pos=\"0 " << num(s * 0.5 * t) << " " << num(0.5 * l) << "\" mass=\""
        << num(kFingerMass) << "\" " << pad << "/>\n"
        << "      </body>\n";
  }
  out << "    </body>\n";
}

void actuators(std::ostringstream& out, const PhysicsOptions& o, const ModelSubset& subset) {
  const auto servo = [&](const char* joint, double kp, double force) {
    out << "    <position name=\"" << joint << "\" joint=\"" << joint << "\" kp=\"" << num(kp)
        << "\" forcelimited=\"true\" forcerange=\"" << num(-force) << " " << num(force) << "\"/>\n";
  };
  if (subset.pusher) {
    servo(kPusherJoints[0], o.servo_stiffness, o.push_force);
    servo(kPusherJoints[1], o.servo_stiffness, o.push_force);
    servo(kPusherJoints[2], o.servo_stiffness, o.lift_force);
  }
  if (!subset.gripper) return;
  servo(kGripperJoints[0], o.servo_stiffness, o.push_force);
  servo(kGripperJoints[1], o.servo_stiffness, o.push_force);
  servo(kGripperJoints[2], o.servo_stiffness, o.lift_force);
  servo(kGripperJoints[3], 20.0, 3.0);
  out << "    <position name=\"" << kFingerActuator << "\" joint=\"" << kFingerJoints[0]
      << "\" kp=\"5000\" forcelimited=\"true\" forcerange=\"" << num(-o.grip_force) << " " << num(o.grip_force)
      << "\"/>\n";
}

}  // namespace

bool is_floor(const SceneObject& object, std::size_t part) {
  const Part& p = object.parts[part];
  if (!object.fixed || p.shape.kind() != ShapeKind::box) return false;
  const Eigen::Vector3f h = p.shape.half_extents();
  const Eigen::Matrix3f r = object.part_pose(part).linear();
  return h.x() >= 1.0f && h.y() >= 1.0f && std::abs(r(2, 2)) > 0.999f;
}

std::string object_body_name(std::size_t object) { return "object_" + std::to_string(object); }

std::string cap_name(std::size_t object, std::size_t part) {
  return "cap_" + std::to_string(object) + "_" + std::to_string(part);
}

Eigen::Vector3d pusher_park() { return {-0.8, -0.4, 1.8}; }
Eigen::Vector3d gripper_park() { return {-0.8, 0.4, 1.8}; }

double volume(const Shape& shape) {
  const Eigen::Vector3d h = shape.half_extents().cast<double>();
  switch (shape.kind()) {
    case ShapeKind::box: return 8.0 * h.x() * h.y() * h.z();
    case ShapeKind::cylinder: return kPi * h.x() * h.x() * 2.0 * h.z();
    case ShapeKind::sphere: return 4.0 / 3.0 * kPi * h.x() * h.x() * h.x();
    case ShapeKind::capsule: return kPi * h.x() * h.x() * 2.0 * (h.z() - h.x()) + 4.0 / 3.0 * kPi * h.x() * h.x() * h.x();
  }
  return 0.0;
}

Eigen::Vector3f cap_axis(const SceneObject& object, std::size_t part) {
  const Part& p = object.parts[part];
  const Eigen::Vector3f centre_in_cap =
      object.part_pose(part).inverse(Eigen::Isometry) * object.world_box().center();
  Eigen::Vector3f axis = Eigen::Vector3f::UnitZ();
  if (p.shape.kind() == ShapeKind::box) {
    Eigen::Vector3f::Index thinnest = 2;
    p.shape.half_extents().minCoeff(&thinnest);
    axis = Eigen::Vector3f::Unit(thinnest);
  } else if (p.shape.kind() == ShapeKind::sphere) {
    axis = centre_in_cap.norm() > 1e-6f ? Eigen::Vector3f(centre_in_cap.normalized()) : axis;
  }
  return axis.dot(centre_in_cap) < 0.0f ? Eigen::Vector3f(-axis) : axis;
}

std::string scene_to_mjcf(const Scene& scene, const PhysicsOptions& options, const ModelSubset& subset) {
  options.validate();
  const auto included = [&](std::size_t i) { return subset.holds(i); };
  std::size_t colliding = 0, movable = 0, caps = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    if (!object.fixed && !included(i)) continue;
    movable += object.fixed ? 0 : 1;
    for (const Part& part : object.parts) {
      colliding += part.collides ? 1 : 0;
      caps += part.role == PartRole::cap && subset.caps_move(i) ? 1 : 0;
    }
  }
  // Contacts: a resting object has a few per part it stands on; 8 per
  // movable object plus the caps and effectors is plenty (World::step
  // checks after every step that none was dropped). Constraint rows: 4 per
  // contact (pyramidal friction cone) plus limits and the fingers' coupling.
  // mjData holds njmax² numbers, so these are kept tight.
  const std::size_t contacts = 60 + 8 * movable + 2 * caps;
  (void)colliding;
  std::ostringstream out;
  out << "<mujoco model=\"scene\">\n"
      << "  <compiler angle=\"radian\" inertiafromgeom=\"true\" boundmass=\"1e-4\" boundinertia=\"1e-9\"/>\n"
      << "  <option timestep=\"" << num(options.timestep) << "\" gravity=\"0 0 " << num(-kGravity)
      << "\" integrator=\"Euler\" cone=\"pyramidal\">\n"
      << "    <flag multiccd=\"enable\"/>\n"
      << "  </option>\n"
      << "  <size nconmax=\"" << contacts << "\" njmax=\"" << 4 * contacts + 40 << "\"/>\n"
      << "  <worldbody>\n";
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].fixed) fixed_object(out, scene.objects[i], i, options, subset.caps_move(i));
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (!scene.objects[i].fixed && included(i)) movable_object(out, scene.objects[i], i);
  }
  effectors(out, options, subset);
  out << "  </worldbody>\n";
  if (subset.gripper) {
    out << "  <equality>\n"
        << "    <joint joint1=\"" << kFingerJoints[1] << "\" joint2=\"" << kFingerJoints[0]
        << "\" polycoef=\"0 1 0 0 0\"/>\n"
        << "  </equality>\n";
  }
  if (caps > 0) {
    // A cap slides into its housing: it touches the fingertip and the
    // objects, never the fixed geometry it is mounted in.
    out << "  <contact>\n";
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      for (std::size_t p = 0; p < scene.objects[i].parts.size(); ++p) {
        if (scene.objects[i].parts[p].role == PartRole::cap && subset.caps_move(i)) {
          out << "    <exclude body1=\"" << cap_name(i, p) << "\" body2=\"world\"/>\n";
        }
      }
    }
    out << "  </contact>\n";
  }
  out << "  <actuator>\n";
  actuators(out, options, subset);
  out << "  </actuator>\n"
      << "</mujoco>\n";
  return out.str();
}

}  // namespace affmap::robot::sim
