#include "server/cli/sim_command.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>

#include <CLI/CLI.hpp>

#include "engine/core/error.h"
#include "engine/perception/cloud_io.h"
#include "engine/perception/display.h"
#include "robot/sim/scene_check.h"
#include "robot/sim/scene_generator.h"
#include "robot/sim/scene_json.h"
#include "robot/sim/sim_robot.h"
#include "db/store.h"
#include "server/run/detector_sweep.h"
#include "server/run/run_builder.h"

namespace affmap::server::cli {
namespace {

struct SimArgs {
  std::string scene = "kitchen";
  std::uint64_t seed = 0;
};

struct SnapshotArgs {
  std::string out, png, truth;
};

struct GenerateArgs {
  std::uint64_t seed = 0;
  std::string family = "tuning", out;
};

struct CheckArgs {
  std::string scene;
};

struct SweepArgs {
  std::string config, csv, db;
  std::int64_t run = 0;
  std::vector<std::string> objects;
  int per_object = 0;
};

struct ActArgs {
  std::string primitive = "push", at, normal, frame = "camera", arm = "automatic", out;
};

Eigen::Vector3f parse_xyz(const std::string& text, const std::string& what) {
  std::stringstream in(text);
  Eigen::Vector3f v;
  char comma1 = 0, comma2 = 0;
  if (!(in >> v.x() >> comma1 >> v.y() >> comma2 >> v.z()) || comma1 != ',' || comma2 != ',' ||
      !(in >> std::ws).eof() || !v.allFinite()) {
    throw Error(what + " must be X,Y,Z (three numbers), got \"" + text + "\"");
  }
  return v;
}

std::unique_ptr<robot::sim::SimRobot> make(const SimArgs& args) {
  robot::sim::SimOptions options;
  options.seed = args.seed;
  return robot::sim::make_sim_robot(args.scene, options);
}

void snapshot(const SimArgs& sim, const SnapshotArgs& args) {
  auto robot = make(sim);
  core::Observation seen = robot->observe();
  core::Cloud& cloud = seen.cloud;
  if (!args.truth.empty()) {
    // label 1 where the points afford it (ground truth, for looking at).
    const std::vector<std::uint8_t> truth = robot->ground_truth(args.truth, cloud);
    cloud.labels.assign(truth.begin(), truth.end());
  } else {
    // label = object index + 1 (0: none).
    const std::vector<int> objects = robot->object_labels(cloud);
    cloud.labels.resize(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) cloud.labels[i] = static_cast<std::uint32_t>(objects[i] + 1);
  }
  engine::perception::save_cloud(args.out, cloud);
  if (!args.png.empty() && seen.rgb) engine::perception::write_png(args.png, *seen.rgb);
  std::printf("%s: %zu points (%zu valid), %ux%u, labels: %s\n", args.out.c_str(), cloud.size(),
              cloud.valid_count(), cloud.width, cloud.height,
              args.truth.empty() ? "object index + 1" : ("1 where it affords " + args.truth).c_str());
}

void act(const SimArgs& sim, const ActArgs& args) {
  auto robot = make(sim);
  robot->observe();
  core::Action action;
  action.primitive = core::parse_primitive(args.primitive);
  action.arm = core::parse_arm(args.arm);
  Eigen::Vector3f target = parse_xyz(args.at, "--at");
  Eigen::Vector3f normal = args.normal.empty() ? Eigen::Vector3f(0, 0, 1) : parse_xyz(args.normal, "--normal");
  if (args.frame == "world") {
    const Eigen::Isometry3f camera_from_world = robot->world_from_camera().inverse();
    target = camera_from_world * target;
    normal = camera_from_world.linear() * normal;
  } else if (args.normal.empty()) {
    normal = -target.normalized();  // a surface facing the camera
  }
  if (normal.norm() < 1e-6f) throw Error("--normal must not be zero");
  action.target = target;
  action.normal = normal.normalized();
  robot->execute(action);
  // The frame after the action shows its result; then the experimenter puts
  // back what strayed, which the printed effect reports.
  const core::Observation after = robot->observe();
  std::printf("%s\n", robot::sim::to_string(action.primitive, robot->last_effect()).c_str());
  if (!args.out.empty()) engine::perception::save_cloud(args.out, after.cloud);
}

/// The preset and the state a sweep from stored run `id` starts from: the
/// run's own config and its simulator after its last iteration.
std::pair<engine::explore::ExperimentConfig, nlohmann::json> stored_start(const std::string& db_path,
                                                                        std::int64_t id) {
  const auto store = db::Store::open_reader(db_path);
  const db::RunInfo info = store->run(id);
  const StoredRunConfig stored = parse_stored_run_config(info.config, id);
  if (stored.robot.kind != RobotChoice::Kind::sim) {
    throw Error("--run " + std::to_string(id) + " ran on " + to_string(stored.robot) +
                ": the sweep needs the simulator's state (its truth)");
  }
  const db::ResumeState resume = store->load_resume(id);
  if (!resume.state.is_object() || !resume.state.contains("robot")) {
    throw Error("--run " + std::to_string(id) + " has no iteration stored yet: sweep its preset with --config");
  }
  return {stored.config, resume.state.at("robot")};
}

void sweep(const SimArgs& sim, bool scene_given, bool seed_given, const SweepArgs& args) {
  if (args.config.empty() == (args.run == 0)) {
    throw Error("sim sweep takes --config PRESET or --db STORE --run ID (a stored run's state), one of them");
  }
  if ((args.run == 0) != args.db.empty()) throw Error("--db and --run go together");
  SweepOptions options;
  engine::explore::ExperimentConfig config;
  if (args.run != 0) {
    // The run's scene and seed are in its state: another would not match it.
    if (scene_given) throw Error("--scene: a stored run is swept on its own scene");
    if (seed_given) throw Error("--seed: a stored run is swept with its own seed");
    std::tie(config, options.start_state) = stored_start(args.db, args.run);
  } else {
    config = engine::explore::load_experiment(args.config);
  }
  if (scene_given) options.scene = sim.scene;
  options.objects = args.objects;
  options.per_object = args.per_object;
  // As `affmap run --seed`: the robot's seed is derived from the run's.
  const std::uint64_t seed = seed_given ? sim.seed : config.seed;
  const SweepResult result =
      sweep_detector(config, seed, options, [](const SweepResult& so_far, std::size_t planned) {
        const std::size_t done = so_far.rows.size();
        if (done % 25 == 0 || done == planned) std::fprintf(stderr, "sweep: %zu of %zu actions\n", done, planned);
      });
  std::printf("%s", sweep_table(result).c_str());
  if (!args.csv.empty()) {
    write_sweep_csv(args.csv, result);
    std::printf("rows: %s\n", args.csv.c_str());
  }
}

void generate(const GenerateArgs& args) {
  const robot::sim::GeneratedScene g = robot::sim::generate_scene(args.family, args.seed);
  std::ofstream out(args.out, std::ios::binary);
  if (!(out << g.text) || !out.flush()) throw Error(args.out + ": cannot write the scene file");
  int held_out = 0;
  for (const auto& o : g.objects) held_out += o.held_out ? 1 : 0;
  std::printf("%s: scene %s, %zu movable objects", args.out.c_str(), g.name.c_str(), g.objects.size());
  if (held_out > 0) std::printf(" (%d of held-out kinds)", held_out);
  if (g.caps > 0) {
    std::printf(", a panel of %d caps at the %s, the screen at the %s", g.caps, g.panel_place.c_str(),
                g.screen_place.c_str());
  } else {
    std::printf(", no panel or screen");
  }
  std::printf("; %d redraw%s\n", g.redraws, g.redraws == 1 ? "" : "s");
  for (const std::string& why : g.refusals) std::printf("  redrawn: %s\n", why.c_str());
}

void check(const CheckArgs& args) {
  const robot::sim::Scene scene = robot::sim::load_scene(args.scene);
  robot::sim::SceneCheck c;
  try {
    c = robot::sim::check_scene(scene);
  } catch (const Error& e) {
    throw Error(args.scene + ": not a valid scene: " + e.what());
  }
  std::printf("%s: valid: %zu objects (%zu movable), %zu parts (%zu colliding)", args.scene.c_str(), c.objects,
              c.movable, c.parts, c.colliding_parts);
  if (!c.most_moved.empty()) {
    std::printf("; while settling, %s moved most: %.1f mm and %.1f°", c.most_moved.c_str(), 1000.0 * c.moved,
                c.turned);
  }
  std::printf("\n");
}

std::string families_help() {
  std::string text =
      "Write a procedural table scene, a pure function of (family, seed), checked by the physics. "
      "Families (a fixed split):";
  for (const auto& f : robot::sim::scene_families()) text += "\n  " + f.name + ": " + f.purpose;
  const std::vector<std::string> held = robot::sim::held_out_kinds();
  std::string regular, held_out;
  for (const std::string& k : robot::sim::object_kinds()) {
    std::string& list = std::find(held.begin(), held.end(), k) == held.end() ? regular : held_out;
    list += (list.empty() ? "" : ", ") + k;
  }
  text += "\nKinds of every family: " + regular + ".\nHeld out (novel families only): " + held_out +
          ".\nEvery scene of tuning, eval and novel has the button panel and the screen.";
  return text;
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto sim = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand("sim", "The built-in simulator: a simulated PR2 at a toy kitchen");
  cmd->require_subcommand(1);
  CLI::Option* scene =
      cmd->add_option("--scene", sim->scene, "scene name (configs/scenes) or .json path")->capture_default_str();
  CLI::Option* seed = cmd->add_option("--seed", sim->seed,
                                      "sensor noise and physics seed (sweep: the run's seed, as affmap run "
                                      "--seed; default the preset's)")
                          ->capture_default_str();

  auto shot = std::make_shared<SnapshotArgs>();
  CLI::App* snap = cmd->add_subcommand(
      "snapshot", "Write one Kinect frame (PCD/PLY, label = object index + 1, or the ground truth "
                  "of an affordance with --truth) and the camera image");
  snap->add_option("--out", shot->out, "cloud file (.pcd or .ply)")->required();
  snap->add_option("--png", shot->png, "the RGB image of the camera");
  snap->add_option("--truth", shot->truth, "label points that afford it")
      ->check(CLI::IsMember({"push", "press", "lift"}));
  snap->callback([sim, shot] { snapshot(*sim, *shot); });

  auto gen = std::make_shared<GenerateArgs>();
  CLI::App* g = cmd->add_subcommand("generate", families_help());
  g->add_option("--seed", gen->seed, "the scene's seed (in its family's range)")->required();
  g->add_option("--family", gen->family, "tuning, eval, novel, or one of them with -pushlift")
      ->capture_default_str();
  g->add_option("--out", gen->out, "the scene file to write (.json)")->required();
  g->callback([gen] { generate(*gen); });

  auto chk = std::make_shared<CheckArgs>();
  CLI::App* c = cmd->add_subcommand(
      "check", "Build a scene's physics and report whether it is valid: objects, parts, colliding parts, and "
               "how far the most-moved object went while settling");
  c->add_option("--scene", chk->scene, "scene file (.json)")->required()->check(CLI::ExistingFile);
  c->callback([chk] { check(*chk); });

  auto act_args = std::make_shared<ActArgs>();
  CLI::App* a = cmd->add_subcommand("act", "Apply one primitive and print what moved");
  a->add_option("--primitive", act_args->primitive, "push, press or lift")
      ->check(CLI::IsMember({"push", "press", "lift"}))
      ->capture_default_str();
  a->add_option("--at", act_args->at, "target X,Y,Z in metres")->required();
  a->add_option("--normal", act_args->normal,
                "surface normal X,Y,Z (default: facing the camera; world: up)");
  a->add_option("--frame", act_args->frame, "camera (optical frame) or world (PR2 base)")
      ->check(CLI::IsMember({"camera", "world"}))
      ->capture_default_str();
  a->add_option("--arm", act_args->arm, "automatic, left or right")->capture_default_str();
  a->add_option("--out", act_args->out, "write the frame seen after the action here");
  a->callback([sim, act_args] { act(*sim, *act_args); });

  auto sweep_args = std::make_shared<SweepArgs>();
  CLI::App* w = cmd->add_subcommand(
      "sweep",
      "Check a run's effect detector against the simulator's ground truth: the preset's primitive at every "
      "supervoxel of the first frame, each from the same state, labelled by the preset's detector; prints the "
      "agreement per object (the scene: --scene, else the preset's robot.sim.scene; or, with --db and --run, "
      "a stored run's scene as its last iteration left it, with its preset)");
  w->add_option("--config", sweep_args->config, "experiment preset (configs/experiments/*.json)")
      ->check(CLI::ExistingFile);
  w->add_option("--db", sweep_args->db, "the store of --run (affmap run --db)")->check(CLI::ExistingFile);
  w->add_option("--run", sweep_args->run, "sweep from this stored sim run's state after its last iteration")
      ->check(CLI::PositiveNumber);
  w->add_option("--objects", sweep_args->objects, "only the supervoxels on these objects (names, comma-separated)")
      ->delimiter(',');
  w->add_option("--per-object", sweep_args->per_object, "at most this many supervoxels per object (0: all)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  w->add_option("--csv", sweep_args->csv, "write one row per action here");
  w->callback([sim, scene, seed, sweep_args] { sweep(*sim, scene->count() > 0, seed->count() > 0, *sweep_args); });
}

}  // namespace affmap::server::cli
