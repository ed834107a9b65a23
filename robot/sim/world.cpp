#include "robot/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "robot/sim/mjcf.h"

namespace affmap::robot::sim {
namespace {

constexpr double kGravity = 9.81;
/// A sleeper wakes when something moving comes this close (metres) to its
/// bounding sphere; checked every kWakeEvery steps, in which nothing on a
/// table moves more than a few millimetres.
constexpr double kWakeMargin = 0.03;
constexpr int kWakeEvery = 5;
constexpr int kEffectorPusher = -2;
constexpr int kEffectorGripper = -3;

/// MuJoCo's own box-box collider (2.2), kept to be called by ours.
mjfCollision mujoco_box_box = nullptr;

/// MuJoCo's box-box collider, without the contacts it invents: for two boxes
/// resting face to face it can return, beside the right contact, one as deep
/// as a whole box (a known defect of that collider), which the solver
/// resolves by throwing both boxes apart or by diverging. That contact is
/// at least a box's whole thickness deep; one deeper than the thinnest
/// thickness of the two boxes cannot be real between boxes that never pass
/// through each other (a gripper's squeeze is a few millimetres), so it is
/// dropped.
int box_box(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const int n = mujoco_box_box(m, d, con, g1, g2, margin);
  mjtNum thinnest = m->geom_size[3 * g1];
  for (int k = 0; k < 3; ++k) thinnest = std::min({thinnest, m->geom_size[3 * g1 + k], m->geom_size[3 * g2 + k]});
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (con[i].dist < -2.0 * thinnest) continue;
    if (kept != i) con[kept] = con[i];
    ++kept;
  }
  return kept;
}

/// MuJoCo's errors are internal failures (out of memory, a corrupt model):
/// say so and stop, with the message, rather than exit silently. Warnings
/// are counted in mjData and checked after every step. Box-box contacts go
/// through box_box().
void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mujoco_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    if (mujoco_box_box != nullptr) mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = box_box;
    mju_user_error = [](const char* message) {
      std::fprintf(stderr, "affmap: MuJoCo failed: %s\n", message);
      std::abort();
    };
    mju_user_warning = [](const char*) {};
  });
}

mjModel* compile(const std::string& xml) {
  install_handlers();
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(xml.size())) != 0) {
    throw Error("sim: cannot hold the scene's physics model in memory");
  }
  const int file = mj_findFileVFS(vfs.get(), "scene.xml");
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* model = mj_loadXML("scene.xml", vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr) throw Error(std::string("sim: the scene's physics model does not compile: ") + error);
  return model;
}

int id_of(const mjModel* m, int type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw Error("sim: the physics model has no \"" + name + "\"");
  return id;
}

Eigen::Isometry3d from_qpos(const mjtNum* q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(q[0], q[1], q[2]);
  pose.linear() = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized().toRotationMatrix();
  return pose;
}

nlohmann::json numbers(const mjtNum* v, int n) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < n; ++i) out.push_back(v[i]);
  return out;
}

void read_numbers(const nlohmann::json& state, const char* key, mjtNum* v, int n) {
  if (!state.is_object() || !state.contains(key)) throw Error(std::string("sim state: physics has no \"") + key + "\"");
  const nlohmann::json& a = state.at(key);
  if (!a.is_array() || static_cast<int>(a.size()) != n) {
    throw Error(std::string("sim state: physics \"") + key + "\" must hold " + std::to_string(n) +
                " numbers (is the scene the run's?)");
  }
  for (int i = 0; i < n; ++i) {
    if (!a[static_cast<std::size_t>(i)].is_number()) throw Error(std::string("sim state: physics \"") + key + "\" must hold numbers");
    v[i] = a[static_cast<std::size_t>(i)].get<double>();
  }
}

double angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

void World::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void World::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

World::World(const Scene& scene, const PhysicsOptions& options)
    : options_(options), mjcf_(scene_to_mjcf(scene, options)), model_(compile(mjcf_)) {
  data_.reset(mj_makeData(model_.get()));
  index(scene, ModelSubset{});
  mj_forward(model_.get(), data_.get());
  check_overlaps(scene);
  std::vector<Eigen::Isometry3d> start;
  for (std::size_t i = 0; i < bodies_.size(); ++i) start.push_back(pose(i));
  settle(2.0);
  check_rest(scene, start);
}

World::World(const Scene& scene, const PhysicsOptions& options, UncheckedTag)
    : options_(options), mjcf_(scene_to_mjcf(scene, options)), model_(compile(mjcf_)) {
  data_.reset(mj_makeData(model_.get()));
  index(scene, ModelSubset{});
  settle(2.0);
}

World World::settled_anyhow(const Scene& scene, const PhysicsOptions& options) {
  return World(scene, options, UncheckedTag{});
}

World::World(const World& other)
    : options_(other.options_),
      mjcf_(other.mjcf_),
      model_(mj_copyModel(nullptr, other.model_.get())),
      data_(mj_copyData(nullptr, model_.get(), other.data_.get())),
      bodies_(other.bodies_),
      fixed_poses_(other.fixed_poses_),
      caps_(other.caps_),
      geom_object_(other.geom_object_),
      contype_(other.contype_),
      conaffinity_(other.conaffinity_),
      pusher_(other.pusher_),
      gripper_(other.gripper_),
      finger_actuator_(other.finger_actuator_),
      finger_qpos_{other.finger_qpos_[0], other.finger_qpos_[1]},
      finger_dof_{other.finger_dof_[0], other.finger_dof_[1]},
      finger_geom_(other.finger_geom_),
      finger_pos_(other.finger_pos_),
      finger_quat_(other.finger_quat_),
      finger_length_(other.finger_length_),
      finger_sameframe_(other.finger_sameframe_),
      asleep_(other.asleep_),
      sleep_qpos_(other.sleep_qpos_),
      sleep_qvel_(other.sleep_qvel_),
      saved_(other.saved_) {}

World& World::operator=(const World& other) {
  if (this != &other) {
    World copy(other);
    std::swap(options_, copy.options_);
    std::swap(mjcf_, copy.mjcf_);
    std::swap(model_, copy.model_);
    std::swap(data_, copy.data_);
    std::swap(bodies_, copy.bodies_);
    std::swap(fixed_poses_, copy.fixed_poses_);
    std::swap(caps_, copy.caps_);
    std::swap(geom_object_, copy.geom_object_);
    std::swap(contype_, copy.contype_);
    std::swap(conaffinity_, copy.conaffinity_);
    std::swap(pusher_, copy.pusher_);
    std::swap(gripper_, copy.gripper_);
    std::swap(finger_actuator_, copy.finger_actuator_);
    std::swap(finger_geom_, copy.finger_geom_);
    std::swap(finger_pos_, copy.finger_pos_);
    std::swap(finger_quat_, copy.finger_quat_);
    std::swap(finger_length_, copy.finger_length_);
    std::swap(finger_sameframe_, copy.finger_sameframe_);
    std::swap(finger_qpos_, copy.finger_qpos_);
    std::swap(finger_dof_, copy.finger_dof_);
    std::swap(asleep_, copy.asleep_);
    std::swap(sleep_qpos_, copy.sleep_qpos_);
    std::swap(sleep_qvel_, copy.sleep_qvel_);
    std::swap(saved_, copy.saved_);
  }
  return *this;
}

World::~World() = default;

World::World(const Scene& scene, const PhysicsOptions& options, const ModelSubset& subset, LocalTag)
    : options_(options), mjcf_(scene_to_mjcf(scene, options, subset)), model_(compile(mjcf_)) {
  data_.reset(mj_makeData(model_.get()));
  index(scene, subset);
}

std::unique_ptr<World> World::local(const World& full, const Scene& scene, const ModelSubset& subset) {
  std::unique_ptr<World> world(new World(scene, full.options_, subset, LocalTag{}));
  world->copy_state_from(full);
  return world;
}

void World::copy_state_from(const World& other) {
  // The state alone (what mj_step reads), object by object so that a full
  // and a local world exchange it; the rest of mjData is recomputed by the
  // next step, and copying it all would copy njmax² numbers.
  mjModel* m = model_.get();
  mjData* d = data_.get();
  const mjData* o = other.data_.get();
  d->time = o->time;
  std::copy(contype_.begin(), contype_.end(), m->geom_contype);
  std::copy(conaffinity_.begin(), conaffinity_.end(), m->geom_conaffinity);
  std::fill(asleep_.begin(), asleep_.end(), false);
  const auto block = [&](int mine, int theirs, int n, const mjtNum* from, mjtNum* to) {
    std::copy_n(from + theirs, n, to + mine);
  };
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    const Body& ob = other.bodies_[i];
    if (b.body < 0 || ob.body < 0) continue;
    block(b.qpos, ob.qpos, 7, o->qpos, d->qpos);
    block(b.dof, ob.dof, 6, o->qvel, d->qvel);
    block(b.dof, ob.dof, 6, o->qacc_warmstart, d->qacc_warmstart);
    if (other.asleep_[i]) {
      set_asleep(i, true);
      std::copy_n(&other.sleep_qpos_[7 * i], 7, &sleep_qpos_[7 * i]);
      std::copy_n(&other.sleep_qvel_[6 * i], 6, &sleep_qvel_[6 * i]);
    }
  }
  for (const Cap& cap : caps_) {
    for (const Cap& theirs : other.caps_) {
      if (theirs.object != cap.object || theirs.part != cap.part) continue;
      const int dof = model_->jnt_dofadr[cap.joint], their_dof = other.model_->jnt_dofadr[theirs.joint];
      d->qpos[cap.qpos] = o->qpos[theirs.qpos];
      d->qvel[dof] = o->qvel[their_dof];
      d->qacc_warmstart[dof] = o->qacc_warmstart[their_dof];
    }
  }
  for (const auto& [mine, theirs] : {std::pair<const Servo*, const Servo*>{&pusher_, &other.pusher_},
                                     std::pair<const Servo*, const Servo*>{&gripper_, &other.gripper_}}) {
    if (mine->body < 0 || theirs->body < 0) continue;
    for (int k = 0; k < 4 && mine->joints[k] >= 0; ++k) {
      d->qpos[mine->joints[k]] = o->qpos[theirs->joints[k]];
      d->qvel[mine->dofs[k]] = o->qvel[theirs->dofs[k]];
      d->qacc_warmstart[mine->dofs[k]] = o->qacc_warmstart[theirs->dofs[k]];
      d->ctrl[mine->actuators[k]] = o->ctrl[theirs->actuators[k]];
    }
  }
  if (finger_actuator_ >= 0 && other.finger_actuator_ >= 0) {
    for (int side = 0; side < 2; ++side) {
      d->qpos[finger_qpos_[side]] = o->qpos[other.finger_qpos_[side]];
      d->qvel[finger_dof_[side]] = o->qvel[other.finger_dof_[side]];
      d->qacc_warmstart[finger_dof_[side]] = o->qacc_warmstart[other.finger_dof_[side]];
    }
    d->ctrl[finger_actuator_] = o->ctrl[other.finger_actuator_];
  }
  std::fill_n(d->warning, static_cast<int>(mjNWARNING), mjWarningStat{});
}

void World::index(const Scene& scene, const ModelSubset& subset) {
  const mjModel* m = model_.get();
  bodies_.assign(scene.objects.size(), Body{});
  fixed_poses_.clear();
  geom_object_.assign(static_cast<std::size_t>(m->ngeom), -1);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& object = scene.objects[i];
    bodies_[i].name = object.name;
    fixed_poses_.push_back(object.pose.cast<double>());
    for (std::size_t p = 0; p < object.parts.size(); ++p) {
      if (object.fixed && object.parts[p].role == PartRole::cap && subset.caps_move(i)) {
        Cap cap;
        cap.object = i, cap.part = p;
        cap.body = id_of(m, mjOBJ_BODY, cap_name(i, p));
        cap.joint = id_of(m, mjOBJ_JOINT, cap_name(i, p));
        cap.qpos = m->jnt_qposadr[cap.joint];
        cap.rest = object.parts[p].pose.cast<double>();
        cap.axis = cap_axis(object, p).cast<double>();
        caps_.push_back(cap);
        geom_object_[static_cast<std::size_t>(id_of(m, mjOBJ_GEOM, cap_name(i, p)))] = static_cast<int>(i);
      } else if (object.fixed) {
        geom_object_[static_cast<std::size_t>(id_of(m, mjOBJ_GEOM, "fixed_" + std::to_string(i) + "_" + std::to_string(p)))] =
            static_cast<int>(i);
      }
    }
    if (object.fixed) continue;
    Body& b = bodies_[i];
    if (!subset.holds(i)) {
      b.present = false;
      continue;
    }
    b.body = id_of(m, mjOBJ_BODY, object_body_name(i));
    const int joint = m->body_jntadr[b.body];
    b.qpos = m->jnt_qposadr[joint];
    b.dof = m->jnt_dofadr[joint];
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != b.body) continue;
      b.geoms.push_back(g);
      geom_object_[static_cast<std::size_t>(g)] = static_cast<int>(i);
      const Eigen::Vector3d at(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
      b.radius = std::max(b.radius, at.norm() + m->geom_rbound[g]);
    }
  }
  const auto servo_of = [&](const char* body, const char* const* joints, int n) {
    Servo s;
    s.body = id_of(m, mjOBJ_BODY, body);
    for (int k = 0; k < n; ++k) {
      const int j = id_of(m, mjOBJ_JOINT, joints[k]);
      s.joints[k] = m->jnt_qposadr[j];
      s.dofs[k] = m->jnt_dofadr[j];
      s.actuators[k] = id_of(m, mjOBJ_ACTUATOR, joints[k]);
    }
    s.mass = m->body_subtreemass[s.body];
    return s;
  };
  pusher_ = subset.pusher ? servo_of(kPusher, kPusherJoints, 3) : Servo{};
  if (subset.pusher) {
    finger_geom_ = id_of(m, mjOBJ_GEOM, "pusher_tip");
    const mjtNum* pos = m->geom_pos + 3 * finger_geom_;
    finger_pos_ = Eigen::Vector3d(pos[0], pos[1], pos[2]);
    const mjtNum* quat = m->geom_quat + 4 * finger_geom_;
    finger_quat_ = Eigen::Vector4d(quat[0], quat[1], quat[2], quat[3]);
    finger_sameframe_ = m->geom_sameframe[finger_geom_];
    finger_length_ = 2.0 * finger_pos_.norm();
  }
  gripper_ = subset.gripper ? servo_of(kGripper, kGripperJoints, 4) : Servo{};
  if (subset.gripper) {
    finger_actuator_ = id_of(m, mjOBJ_ACTUATOR, kFingerActuator);
    for (int side = 0; side < 2; ++side) {
      const int joint = id_of(m, mjOBJ_JOINT, kFingerJoints[side]);
      finger_qpos_[side] = m->jnt_qposadr[joint];
      finger_dof_[side] = m->jnt_dofadr[joint];
    }
  }
  for (int g = 0; g < m->ngeom; ++g) {
    int b = m->geom_bodyid[g];
    while (b > 0 && b != pusher_.body && b != gripper_.body) b = m->body_parentid[b];
    if (b > 0 && b == pusher_.body) geom_object_[static_cast<std::size_t>(g)] = kEffectorPusher;
    if (b > 0 && b == gripper_.body) geom_object_[static_cast<std::size_t>(g)] = kEffectorGripper;
  }
  contype_.assign(m->geom_contype, m->geom_contype + m->ngeom);
  conaffinity_.assign(m->geom_conaffinity, m->geom_conaffinity + m->ngeom);
  asleep_.assign(scene.objects.size(), false);
  sleep_qpos_.assign(7 * scene.objects.size(), 0.0);
  sleep_qvel_.assign(6 * scene.objects.size(), 0.0);
  // The servos carry the effectors' own weight (the arm's controller does).
  for (const Servo* s : {&pusher_, &gripper_}) {
    if (s->body >= 0) data_->qfrc_applied[s->dofs[2]] = s->mass * kGravity;
  }
}

void World::check_overlaps(const Scene& scene) const {
  const mjData* d = data_.get();
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    const int a = geom_object_[static_cast<std::size_t>(contact.geom1)];
    const int b = geom_object_[static_cast<std::size_t>(contact.geom2)];
    if (a < 0 || b < 0 || a == b || contact.dist > -0.003) continue;
    char depth[32];
    std::snprintf(depth, sizeof depth, "%.1f", -1000.0 * contact.dist);
    throw Error("objects \"" + scene.objects[static_cast<std::size_t>(a)].name + "\" and \"" +
                scene.objects[static_cast<std::size_t>(b)].name + "\" interpenetrate by " + depth +
                " mm; move one of them");
  }
}

void World::check_rest(const Scene& scene, const std::vector<Eigen::Isometry3d>& start) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body < 0) continue;
    const Eigen::Isometry3d now = pose(i);
    const double moved = (now.translation() - start[i].translation()).norm();
    const double turned = angle_between(now.linear(), start[i].linear()) * 180.0 / 3.14159265358979;
    if (moved <= 0.01 && turned <= 10.0) continue;
    char text[160];
    std::snprintf(text, sizeof text, "it moved %.1f cm and turned %.0f° while settling, to (%.3f, %.3f, %.3f)",
                  100.0 * moved, turned, now.translation().x(), now.translation().y(), now.translation().z());
    throw Error("object \"" + scene.objects[i].name + "\" does not rest where the scene puts it: " + text +
                "; put it on a surface it can stand on");
  }
}

double World::time() const { return data_->time; }

void World::step(int steps) {
  for (int k = 0; k < steps; ++k) {
    const mjModel* m = model_.get();
    mjData* d = data_.get();
    // What the step starts from, to step again when the contact buffer was
    // too small (grow()).
    saved_.time = d->time;
    saved_.qpos.assign(d->qpos, d->qpos + m->nq);
    saved_.qvel.assign(d->qvel, d->qvel + m->nv);
    saved_.act.assign(d->act, d->act + m->na);
    saved_.warm.assign(d->qacc_warmstart, d->qacc_warmstart + m->nv);
    saved_.ctrl.assign(d->ctrl, d->ctrl + m->nu);
    saved_.applied.assign(d->qfrc_applied, d->qfrc_applied + m->nv);
    mj_step(m, d);
    while (d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0) {
      grow();
      m = model_.get();
      d = data_.get();
      mj_step(m, d);
    }
    for (std::size_t i = 0; i < asleep_.size(); ++i) {
      if (!asleep_[i]) continue;
      std::copy_n(&sleep_qpos_[7 * i], 7, d->qpos + bodies_[i].qpos);
      std::copy_n(&sleep_qvel_[6 * i], 6, d->qvel + bodies_[i].dof);
    }
    if (d->warning[mjWARN_BADQACC].number > 0) {
      // MuJoCo has reset the data to the model's initial state; what the
      // step started from is put back, so the world stays where it was.
      const int dof = d->warning[mjWARN_BADQACC].lastinfo;
      const int body = dof >= 0 && dof < m->nv ? m->dof_bodyid[dof] : -1;
      int object = -1;
      for (std::size_t i = 0; i < bodies_.size(); ++i) {
        if (body >= 0 && bodies_[i].body == body) object = static_cast<int>(i);
      }
      const char* name = body >= 0 ? mj_id2name(m, mjOBJ_BODY, body) : nullptr;
      const std::string what = object >= 0 ? "\"" + bodies_[static_cast<std::size_t>(object)].name + "\""
                               : name      ? std::string(name)
                                           : std::string("an unnamed body");
      const double at = saved_.time;
      restore_saved();
      throw PhysicsDiverged(
          "sim: the physics diverged at t = " + std::to_string(at) + " s (bad accelerations of " + what + ")", object);
    }
    if (k % kWakeEvery == kWakeEvery - 1) wake_near_motion();
    if (step_observer_ && ++steps_since_observed_ >= observe_every_) {
      steps_since_observed_ = 0;
      step_observer_(*this);
    }
  }
}

void World::observe_steps(std::function<void(const World&)> observer, int every) {
  if (observer && every < 1) throw Error("sim: a step observer needs a period of at least one step");
  step_observer_ = std::move(observer);
  observe_every_ = every;
  steps_since_observed_ = 0;
}

void World::restore_saved() {
  mjData* d = data_.get();
  d->time = saved_.time;
  std::copy(saved_.qpos.begin(), saved_.qpos.end(), d->qpos);
  std::copy(saved_.qvel.begin(), saved_.qvel.end(), d->qvel);
  std::copy(saved_.act.begin(), saved_.act.end(), d->act);
  std::copy(saved_.warm.begin(), saved_.warm.end(), d->qacc_warmstart);
  std::copy(saved_.ctrl.begin(), saved_.ctrl.end(), d->ctrl);
  std::copy(saved_.applied.begin(), saved_.applied.end(), d->qfrc_applied);
  d->warning[mjWARN_BADQACC].number = 0;
}

void World::grow() {
  // Twice the contacts and constraint rows, the same everything else; the
  // step is then taken again from where it started, so a world that grew
  // steps exactly as one that was big enough from the start.
  const mjModel* old_model = model_.get();
  const std::string key = "<size nconmax=\"";
  const std::size_t at = mjcf_.find(key);
  const std::size_t end = mjcf_.find("/>", at);
  if (at == std::string::npos || end == std::string::npos) throw Error("sim: the physics model has no <size>");
  const int contacts = 2 * old_model->nconmax;
  if (contacts > 40000) throw Error("sim: more than 20000 contacts at once; the scene is too cluttered to simulate");
  mjcf_.replace(at, end - at, key + std::to_string(contacts) + "\" njmax=\"" + std::to_string(4 * contacts + 40) + "\"");
  std::unique_ptr<mjModel_, ModelDeleter> model(compile(mjcf_));
  std::unique_ptr<mjData_, DataDeleter> data(mj_makeData(model.get()));
  mjData* d = data.get();
  d->time = saved_.time;
  std::copy(saved_.qpos.begin(), saved_.qpos.end(), d->qpos);
  std::copy(saved_.qvel.begin(), saved_.qvel.end(), d->qvel);
  std::copy(saved_.act.begin(), saved_.act.end(), d->act);
  std::copy(saved_.warm.begin(), saved_.warm.end(), d->qacc_warmstart);
  std::copy_n(data_->ctrl, model->nu, d->ctrl);
  std::copy_n(data_->qfrc_applied, model->nv, d->qfrc_applied);
  std::copy_n(old_model->geom_contype, model->ngeom, model->geom_contype);
  std::copy_n(old_model->geom_conaffinity, model->ngeom, model->geom_conaffinity);
  if (finger_geom_ >= 0) {  // where point_finger() turned it
    std::copy_n(old_model->geom_pos + 3 * finger_geom_, 3, model->geom_pos + 3 * finger_geom_);
    std::copy_n(old_model->geom_quat + 4 * finger_geom_, 4, model->geom_quat + 4 * finger_geom_);
    model->geom_sameframe[finger_geom_] = old_model->geom_sameframe[finger_geom_];
  }
  model_ = std::move(model);
  data_ = std::move(data);
}

double World::speed(std::size_t i) const {
  const Body& b = bodies_[i];
  const mjtNum* v = data_->qvel + b.dof;
  const double linear = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const double angular = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
  return linear + angular * b.radius;
}

std::vector<Eigen::Isometry3d> World::awake_poses() const {
  std::vector<Eigen::Isometry3d> poses(bodies_.size(), Eigen::Isometry3d::Identity());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body >= 0 && !asleep_[i]) poses[i] = pose(i);
  }
  return poses;
}

bool World::settle(double max_seconds) {
  const int chunk = std::max(1, static_cast<int>(std::lround(0.02 / options_.timestep)));
  const double window = chunk * options_.timestep;
  const double until = time() + max_seconds;
  std::vector<Eigen::Isometry3d> before = awake_poses();
  while (time() < until) {
    step(chunk);
    const std::vector<Eigen::Isometry3d> now = awake_poses();
    bool rest = true;
    for (std::size_t i = 0; i < bodies_.size() && rest; ++i) {
      if (bodies_[i].body < 0 || asleep_[i]) continue;
      const double moved = (now[i].translation() - before[i].translation()).norm() +
                           angle_between(now[i].linear(), before[i].linear()) * bodies_[i].radius;
      rest = moved <= options_.rest_speed * window;
    }
    if (rest) return true;
    before = now;
  }
  return false;
}

void World::set_asleep(std::size_t i, bool asleep) {
  if (asleep_[i] == asleep || bodies_[i].body < 0) return;
  mjModel* m = model_.get();
  const Body& b = bodies_[i];
  if (asleep) {
    std::copy_n(data_->qpos + b.qpos, 7, &sleep_qpos_[7 * i]);
    std::copy_n(data_->qvel + b.dof, 6, &sleep_qvel_[6 * i]);
  }
  for (const int g : b.geoms) {
    m->geom_contype[g] = asleep ? 0 : contype_[static_cast<std::size_t>(g)];
    m->geom_conaffinity[g] = asleep ? 0 : conaffinity_[static_cast<std::size_t>(g)];
  }
  asleep_[i] = asleep;
}

namespace {

/// The world box of geom g as of the last kinematics: exact for boxes,
/// cylinders and spheres, its bounding sphere's for anything else.
Eigen::AlignedBox3d geom_box(const mjModel* m, const mjData* d, int g) {
  const Eigen::Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> r(d->geom_xmat + 9 * g);
  const mjtNum* size = m->geom_size + 3 * g;
  Eigen::Vector3d half = Eigen::Vector3d::Constant(m->geom_rbound[g]);
  switch (m->geom_type[g]) {
    case mjGEOM_BOX: half = r.cwiseAbs() * Eigen::Vector3d(size[0], size[1], size[2]); break;
    case mjGEOM_SPHERE: half = Eigen::Vector3d::Constant(size[0]); break;
    case mjGEOM_CYLINDER:
    case mjGEOM_CAPSULE: {
      const double along = size[1] + (m->geom_type[g] == mjGEOM_CAPSULE ? size[0] : 0.0);
      for (int k = 0; k < 3; ++k) {
        const double a = std::abs(r(k, 2));
        half[k] = size[0] * std::sqrt(std::max(0.0, 1.0 - a * a)) + along * a;
      }
      break;
    }
    default: break;
  }
  return Eigen::AlignedBox3d(c - half, c + half);
}

}  // namespace

Eigen::AlignedBox3d World::box(std::size_t object) const {
  Eigen::AlignedBox3d box;
  for (const int g : bodies_[object].geoms) box.extend(geom_box(model_.get(), data_.get(), g));
  return box;
}

Eigen::AlignedBox3d World::effector_box(Effector effector) const {
  const int mark = effector == Effector::pusher ? kEffectorPusher : kEffectorGripper;
  Eigen::AlignedBox3d box;
  for (int g = 0; g < model_->ngeom; ++g) {
    if (geom_object_[static_cast<std::size_t>(g)] == mark) box.extend(geom_box(model_.get(), data_.get(), g));
  }
  return box;
}

void World::sleep_outside(const Eigen::AlignedBox3d& region) {
  wake_all();
  mj_kinematics(model_.get(), data_.get());
  Eigen::AlignedBox3d grown = region;
  grown.min().array() -= 0.03;
  grown.max().array() += 0.03;
  std::vector<Eigen::AlignedBox3d> boxes(bodies_.size());
  std::vector<bool> awake(bodies_.size(), false);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body < 0) continue;
    boxes[i] = box(i);
    awake[i] = boxes[i].intersects(grown);
  }
  // What touches (within 1 cm) something awake is awake: piles, neighbours.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      if (bodies_[i].body < 0 || awake[i]) continue;
      for (std::size_t j = 0; j < bodies_.size() && !awake[i]; ++j) {
        if (!awake[j]) continue;
        Eigen::AlignedBox3d near = boxes[j];
        near.min().array() -= 0.01;
        near.max().array() += 0.01;
        if (near.intersects(boxes[i])) awake[i] = changed = true;
      }
    }
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body >= 0 && !awake[i]) set_asleep(i, true);
  }
}

void World::wake_all() {
  for (std::size_t i = 0; i < asleep_.size(); ++i) set_asleep(i, false);
}

std::size_t World::sleeping() const {
  return static_cast<std::size_t>(std::count(asleep_.begin(), asleep_.end(), true));
}

void World::wake_near_motion() {
  if (sleeping() == 0) return;
  std::vector<Eigen::AlignedBox3d> moving;
  const double horizon = kWakeEvery * options_.timestep;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body < 0 || asleep_[i]) continue;
    // Objects at rest (soft contacts tremble at a few cm/s) reach no farther
    // than the closeness that kept their neighbours awake.
    Eigen::AlignedBox3d b = box(i);
    const double reach = 0.01 + 2.0 * speed(i) * horizon;
    b.min().array() -= reach;
    b.max().array() += reach;
    moving.push_back(b);
  }
  for (const Effector e : {Effector::pusher, Effector::gripper}) {
    if (servo(e).body < 0) continue;
    Eigen::AlignedBox3d b = effector_box(e);
    b.min().array() -= kWakeMargin;
    b.max().array() += kWakeMargin;
    moving.push_back(b);
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (!asleep_[i]) continue;
    const Eigen::AlignedBox3d mine = box(i);
    for (const Eigen::AlignedBox3d& b : moving) {
      if (b.intersects(mine)) {
        set_asleep(i, false);
        break;
      }
    }
  }
}

Eigen::Isometry3d World::pose(std::size_t object) const {
  const Body& b = bodies_[object];
  if (!b.present) throw Error("sim: object " + std::to_string(object) + " is not simulated in this world");
  if (b.body < 0) return fixed_poses_[object];
  return from_qpos(data_->qpos + b.qpos);
}

void World::place(std::size_t object, const Eigen::Isometry3d& pose) {
  const Body& b = bodies_[object];
  if (b.body < 0) throw Error("sim: a fixed object cannot be placed");
  set_asleep(object, false);
  mjtNum* q = data_->qpos + b.qpos;
  const Eigen::Quaterniond r(pose.linear());
  q[0] = pose.translation().x(), q[1] = pose.translation().y(), q[2] = pose.translation().z();
  q[3] = r.w(), q[4] = r.x(), q[5] = r.y(), q[6] = r.z();
  std::fill_n(data_->qvel + b.dof, 6, 0.0);
}

double World::cap_travel(std::size_t object, std::size_t part) const {
  for (const Cap& cap : caps_) {
    if (cap.object == object && cap.part == part) return data_->qpos[cap.qpos];
  }
  throw Error("sim: part " + std::to_string(part) + " of object " + std::to_string(object) + " is not a cap");
}

double World::deepest_cap_travel() const {
  double deepest = 0.0;
  for (const Cap& cap : caps_) deepest = std::max(deepest, data_->qpos[cap.qpos]);
  return deepest;
}

void World::write_poses(Scene& scene) const {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (bodies_[i].body >= 0) scene.objects[i].pose = pose(i).cast<float>();
  }
  for (const Cap& cap : caps_) {
    scene.objects[cap.object].parts[cap.part].pose =
        (cap.rest * Eigen::Translation3d(cap.axis * data_->qpos[cap.qpos])).cast<float>();
  }
}

std::vector<int> World::touching(Effector effector) const {
  const int mark = effector == Effector::pusher ? kEffectorPusher : kEffectorGripper;
  std::vector<int> out;
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& contact = data_->contact[c];
    if (contact.dist > 0.0) continue;
    const int a = geom_object_[static_cast<std::size_t>(contact.geom1)];
    const int b = geom_object_[static_cast<std::size_t>(contact.geom2)];
    const int other = a == mark ? b : (b == mark ? a : -100);
    if (other >= 0 && std::find(out.begin(), out.end(), other) == out.end()) out.push_back(other);
  }
  return out;
}

int World::overlapping(std::size_t object, double depth) {
  mj_forward(model_.get(), data_.get());
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& contact = data_->contact[c];
    const int a = geom_object_[static_cast<std::size_t>(contact.geom1)];
    const int b = geom_object_[static_cast<std::size_t>(contact.geom2)];
    if (contact.dist >= -depth) continue;
    if (a == static_cast<int>(object) && b >= 0 && b != a) return b;
    if (b == static_cast<int>(object) && a >= 0 && a != b) return a;
  }
  return -1;
}

const World::Servo& World::servo(Effector effector) const {
  return effector == Effector::pusher ? pusher_ : gripper_;
}

void World::put(Effector effector, const Eigen::Vector3d& position, double yaw, double opening) {
  const Servo& s = servo(effector);
  const Eigen::Vector3d park = effector == Effector::pusher ? pusher_park() : gripper_park();
  for (int k = 0; k < 3; ++k) {
    data_->qpos[s.joints[k]] = position[k] - park[k];
    data_->qvel[s.dofs[k]] = 0.0;
    data_->ctrl[s.actuators[k]] = position[k] - park[k];
  }
  if (effector == Effector::gripper) {
    data_->qpos[s.joints[3]] = yaw;
    data_->qvel[s.dofs[3]] = 0.0;
    data_->ctrl[s.actuators[3]] = yaw;
    for (int side = 0; side < 2; ++side) {
      data_->qpos[finger_qpos_[side]] = 0.5 * opening;
      data_->qvel[finger_dof_[side]] = 0.0;
    }
    data_->ctrl[finger_actuator_] = 0.5 * opening;
  }
}

void World::park(Effector effector) {
  put(effector, effector == Effector::pusher ? pusher_park() : gripper_park());
}

void World::point_finger(const Eigen::Vector3d& along) {
  if (finger_geom_ < 0) throw Error("sim: this physics model has no pusher to point");
  if (!along.allFinite() || std::abs(along.norm() - 1.0) > 1e-6) {
    throw Error("sim: the finger's direction must be a unit vector");
  }
  mjtNum* pos = model_->geom_pos + 3 * finger_geom_;
  mjtNum* quat = model_->geom_quat + 4 * finger_geom_;
  if (along == Eigen::Vector3d::UnitZ()) {
    for (int k = 0; k < 3; ++k) pos[k] = finger_pos_[k];
    for (int k = 0; k < 4; ++k) quat[k] = finger_quat_[k];
    model_->geom_sameframe[finger_geom_] = finger_sameframe_;
    return;
  }
  // As built the capsule is the body's inertial frame, and MuJoCo then
  // places it there without reading geom_pos and geom_quat.
  model_->geom_sameframe[finger_geom_] = 0;
  // The capsule runs from the body's origin (the fingertip's centre) to
  // finger_length along `along`; MuJoCo's capsule axis is its local z.
  const Eigen::Vector3d centre = 0.5 * finger_length_ * along;
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), along);
  for (int k = 0; k < 3; ++k) pos[k] = centre[k];
  quat[0] = turn.w(), quat[1] = turn.x(), quat[2] = turn.y(), quat[3] = turn.z();
}

void World::command(Effector effector, const Eigen::Vector3d& position, double yaw) {
  const Servo& s = servo(effector);
  const Eigen::Vector3d park = effector == Effector::pusher ? pusher_park() : gripper_park();
  for (int k = 0; k < 3; ++k) data_->ctrl[s.actuators[k]] = position[k] - park[k];
  if (effector == Effector::gripper) data_->ctrl[s.actuators[3]] = yaw;
}

void World::command_fingers(double opening) { data_->ctrl[finger_actuator_] = 0.5 * opening; }

Eigen::Vector3d World::position(Effector effector) const {
  const Servo& s = servo(effector);
  const Eigen::Vector3d park = effector == Effector::pusher ? pusher_park() : gripper_park();
  return park + Eigen::Vector3d(data_->qpos[s.joints[0]], data_->qpos[s.joints[1]], data_->qpos[s.joints[2]]);
}

double World::opening() const { return data_->qpos[finger_qpos_[0]] + data_->qpos[finger_qpos_[1]]; }

nlohmann::json World::state() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  return {{"time", d->time},
          {"qpos", numbers(d->qpos, m->nq)},
          {"qvel", numbers(d->qvel, m->nv)},
          {"act", numbers(d->act, m->na)},
          {"ctrl", numbers(d->ctrl, m->nu)},
          {"qacc_warmstart", numbers(d->qacc_warmstart, m->nv)}};
}

void World::restore(const nlohmann::json& state) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  wake_all();
  if (!state.is_object() || !state.contains("time") || !state.at("time").is_number()) {
    throw Error("sim state: physics \"time\" must be a number");
  }
  std::vector<mjtNum> qpos(static_cast<std::size_t>(m->nq)), qvel(static_cast<std::size_t>(m->nv)),
      act(static_cast<std::size_t>(m->na)), ctrl(static_cast<std::size_t>(m->nu)),
      warm(static_cast<std::size_t>(m->nv));
  read_numbers(state, "qpos", qpos.data(), m->nq);
  read_numbers(state, "qvel", qvel.data(), m->nv);
  read_numbers(state, "act", act.data(), m->na);
  read_numbers(state, "ctrl", ctrl.data(), m->nu);
  read_numbers(state, "qacc_warmstart", warm.data(), m->nv);
  d->time = state.at("time").get<double>();
  std::copy(qpos.begin(), qpos.end(), d->qpos);
  std::copy(qvel.begin(), qvel.end(), d->qvel);
  std::copy(act.begin(), act.end(), d->act);
  std::copy(ctrl.begin(), ctrl.end(), d->ctrl);
  std::copy(warm.begin(), warm.end(), d->qacc_warmstart);
  // No kinematics here: mj_kinematics renormalises the quaternions in qpos,
  // and a state must continue exactly as it would have.
}

}  // namespace affmap::robot::sim
