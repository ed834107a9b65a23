#include "server/run/scene_experiment.h"

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <unistd.h>

#include <spdlog/spdlog.h>

#include "engine/core/error.h"
#include "engine/explore/experiment_config.h"
#include "robot/sim/scene_json.h"
#include "server/run/affordances_figure.h"
#include "server/run/headless.h"
#include "server/run/pooled_results.h"
#include "server/run/replication_figures.h"
#include "server/run/run_files.h"

namespace affmap::server {
namespace {

namespace fs = std::filesystem;
using engine::explore::ExperimentConfig;

/// One affordance on one scene: its replications and, once they are all
/// done, its best model.
struct Group {
  std::size_t scene = 0, affordance = 0;
  std::vector<ReplicationResult> results;
  std::vector<std::string> errors;  // per replication: why it could not be built
  int started = 0, finished = 0;
  bool done = false;    // best.json written, or given up
  std::string failure;  // why there is no best model
};

class Experiment {
 public:
  Experiment(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options);
  /// Runs everything on options.jobs threads, then writes the pooled results.
  void run();
  std::vector<ProtocolTask> tasks() const;
  ReplicationResult run_task(std::size_t index, const std::function<ReplicationResult(const std::string&)>& done);

 private:
  std::string scene_dir(std::size_t s) const { return options_.out + "/scenes/" + scenes_[s].name; }
  std::string group_dir(const Group& g) const { return scene_dir(g.scene) + "/" + options_.affordances[g.affordance]; }
  Group& group(std::size_t scene, std::size_t affordance) { return groups_[scene * presets_.size() + affordance]; }
  ExperimentConfig config(std::size_t scene, std::size_t affordance);

  void work();
  /// Under the lock: the next replication to run, or false when all is done.
  bool next(std::unique_lock<std::mutex>& lock, std::size_t* g, int* r, std::vector<std::size_t>* scenes_done);
  void run_one(std::size_t g, int r);
  /// curves.png (with `plots`) and best.json of a group whose replications all ran.
  void close_group(Group& g, bool plots = true);
  ReplicationResult replicate(const ExperimentConfig& c, const std::string& dir) const;
  /// Marks `g` done; the scene's index goes to `scenes_done` when it was its last group.
  void mark_done(Group& g, std::vector<std::size_t>* scenes_done);
  /// summary.csv and the affordances figure of a scene, then pooled.csv again.
  void close_scene(std::size_t s);
  std::vector<PooledRun> pooled_runs(bool all);
  void write_pooled();

  std::vector<SceneSource> scenes_;
  SceneExperimentOptions options_;
  std::vector<ExperimentConfig> presets_;
  std::vector<std::vector<std::size_t>> requires_;  // per affordance
  std::vector<std::string> scene_files_;
  std::vector<std::vector<std::string>> movable_;  // per scene: its objects that are not fixed

  std::mutex mutex_;  // guards groups_, scene_done_; workers wait on changed_
  std::condition_variable changed_;
  std::vector<Group> groups_;  // scene-major
  std::vector<bool> scene_done_;
  std::mutex pooled_mutex_;  // one writer of pooled.csv at a time
};

Experiment::Experiment(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options)
    : scenes_(scenes), options_(options) {
  if (options_.affordances.empty()) throw Error("--affordances lists no affordance");
  for (std::size_t a = 0; a < options_.affordances.size(); ++a) {
    const std::string& name = options_.affordances[a];
    ExperimentConfig c = engine::explore::load_experiment(options_.configs + "/" + name + ".json");
    c.iterations = options_.iterations;
    if (options_.metrics_every > 0) c.metrics_every = options_.metrics_every;
    if (!options_.strategy.empty()) {
      c.exploration.strategy =
          options_.strategy == "random" ? engine::explore::Strategy::random : engine::explore::Strategy::cmm;
    }
    std::vector<std::size_t> required;
    for (const std::string& r : c.affordance.requires_) {
      const auto at = std::find(options_.affordances.begin(), options_.affordances.begin() + static_cast<long>(a), r);
      if (at == options_.affordances.begin() + static_cast<long>(a)) {
        throw Error(name + " requires " + r + ": list " + r + " before " + name + " in --affordances");
      }
      required.push_back(static_cast<std::size_t>(at - options_.affordances.begin()));
    }
    if (!c.robot.contains("sim") && !c.robot.empty()) {
      throw Error(name + ": --scenes runs on the simulator, and the preset's robot section has no \"sim\"");
    }
    presets_.push_back(std::move(c));
    requires_.push_back(std::move(required));
  }
  for (std::size_t s = 0; s < scenes_.size(); ++s) {
    fs::create_directories(scene_dir(s));
    const std::string file = fs::absolute(scene_dir(s) + "/scene.json").string();
    if (!options_.scenes_written) {
      write_scene_file(scenes_[s], file);
    } else if (!fs::is_regular_file(file)) {
      throw Error(file + ": the scene's file is missing (the sweep's folder is incomplete)");
    }
    scene_files_.push_back(file);
    std::vector<std::string> movable;
    for (const robot::sim::SceneObject& o : robot::sim::load_scene(file).objects) {
      if (!o.fixed) movable.push_back(o.name);
    }
    movable_.push_back(std::move(movable));
    for (std::size_t a = 0; a < presets_.size(); ++a) {
      Group g;
      g.scene = s;
      g.affordance = a;
      g.results.resize(static_cast<std::size_t>(options_.replications));
      g.errors.resize(g.results.size());
      groups_.push_back(std::move(g));
    }
  }
  scene_done_.assign(scenes_.size(), false);
  spdlog::info("{} scenes ready in {}/scenes", scenes_.size(), options_.out);
}

ExperimentConfig Experiment::config(std::size_t scene, std::size_t affordance) {
  ExperimentConfig c = presets_[affordance];
  c.robot["sim"]["scene"] = scene_files_[scene];
  for (std::size_t r : requires_[affordance]) {
    const std::string best = fs::absolute(group_dir(group(scene, r)) + "/best.json").string();
    c.requirements[options_.affordances[r]] = {{"model", best}};
  }
  c.validate();
  return c;
}

bool Experiment::next(std::unique_lock<std::mutex>& lock, std::size_t* g, int* r,
                      std::vector<std::size_t>* scenes_done) {
  for (;;) {
    bool pending = false;
    for (std::size_t k = 0; k < groups_.size(); ++k) {
      Group& candidate = groups_[k];
      if (candidate.done) continue;
      pending = true;
      if (candidate.started == options_.replications) continue;
      bool ready = true;
      for (std::size_t req : requires_[candidate.affordance]) {
        const Group& needed = group(candidate.scene, req);
        if (!needed.done) {
          ready = false;
        } else if (!needed.failure.empty() && candidate.failure.empty()) {
          candidate.failure = "it requires " + options_.affordances[req] + ", which did not run";
        }
      }
      if (!candidate.failure.empty() && candidate.started == 0) {
        candidate.started = candidate.finished = options_.replications;
        mark_done(candidate, scenes_done);
        continue;
      }
      if (!ready) continue;
      *g = k;
      *r = candidate.started++;
      return true;
    }
    if (!pending) return false;
    if (!scenes_done->empty()) return false;  // let the caller close them first, then come back
    changed_.wait(lock);
  }
}

void Experiment::mark_done(Group& g, std::vector<std::size_t>* scenes_done) {
  g.done = true;
  bool all = true;
  for (std::size_t a = 0; a < presets_.size(); ++a) all = all && group(g.scene, a).done;
  if (all && !scene_done_[g.scene]) {
    scene_done_[g.scene] = true;
    scenes_done->push_back(g.scene);
  }
  changed_.notify_all();
}

void Experiment::run_one(std::size_t k, int r) {
  std::size_t scene = 0, affordance = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    scene = groups_[k].scene;
    affordance = groups_[k].affordance;
  }
  const std::string dir = group_dir(groups_[k]) + "/rep" + std::to_string(r + 1);
  ReplicationResult result;
  std::string error;
  try {
    ExperimentConfig c = config(scene, affordance);
    c.seed = static_cast<std::uint64_t>(options_.seed + r);
    c.classifier.seed = c.seed_for("classifier");
    result = replicate(c, dir);
  } catch (const Error& e) {
    error = e.what();
    spdlog::error("{}: {}", dir, error);
  }
  std::vector<std::size_t> scenes_done;
  Group* finished = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Group& g = groups_[k];
    g.results[static_cast<std::size_t>(r)] = std::move(result);
    g.errors[static_cast<std::size_t>(r)] = std::move(error);
    if (++g.finished == options_.replications) finished = &g;
  }
  if (!finished) return;
  close_group(*finished);  // its replications are all done: nobody else touches it
  {
    std::lock_guard<std::mutex> lock(mutex_);
    mark_done(*finished, &scenes_done);
  }
  for (std::size_t s : scenes_done) close_scene(s);
}

ReplicationResult Experiment::replicate(const ExperimentConfig& c, const std::string& dir) const {
  if (options_.runner) return options_.runner(c, dir);
  HeadlessOptions headless;
  headless.plain_progress = true;
  return run_to_folder(c, RobotChoice{}, options_.configs, dir, headless);
}

void Experiment::close_group(Group& g, bool plots) {
  const std::string dir = group_dir(g);
  const std::string& name = options_.affordances[g.affordance];
  for (std::size_t r = 0; r < g.errors.size(); ++r) {
    if (!g.errors[r].empty() && g.failure.empty()) g.failure = "replication " + std::to_string(r + 1) + ": " + g.errors[r];
  }
  std::vector<std::string> dirs;
  for (std::size_t r = 0; r < g.results.size(); ++r) {
    if (g.errors[r].empty()) dirs.push_back(g.results[r].dir);
  }
  if (plots && !dirs.empty()) plot_curves(dir + "/curves.png", dirs);
  if (!g.failure.empty()) return;
  const std::size_t best = best_replication(g.results);
  // Beside it, then renamed: a reader never sees half a file.
  const std::string partial = dir + "/best.json.partial-" + std::to_string(::getpid());
  fs::copy_file(g.results[best].dir + "/run.json", partial, fs::copy_options::overwrite_existing);
  fs::rename(partial, dir + "/best.json");
  spdlog::info("{} {}: best replication {} (late balanced accuracy {:.3f})", scenes_[g.scene].name, name, best + 1,
               late_accuracy(g.results[best].balanced_accuracy));
}

void Experiment::close_scene(std::size_t s) {
  std::string summary = summary_header();
  std::vector<FigureLayer> layers;
  for (std::size_t a = 0; a < presets_.size(); ++a) {
    const Group& g = group(s, a);
    for (std::size_t r = 0; r < g.results.size(); ++r) {
      if (g.errors[r].empty() && !g.results[r].status.empty()) {
        summary += summary_row(options_.affordances[a], r + 1, options_.seed + static_cast<std::int64_t>(r), g.results[r]);
      }
    }
    if (g.failure.empty()) layers.push_back({options_.affordances[a], group_dir(g) + "/best.json"});
  }
  std::ofstream(scene_dir(s) + "/summary.csv") << summary;
  try {
    ExperimentConfig c = presets_.front();
    c.robot["sim"]["scene"] = scene_files_[s];
    write_affordances_figure(scene_dir(s), c, layers, static_cast<std::uint64_t>(options_.seed));
  } catch (const Error& e) {
    spdlog::warn("{}: no affordances figure: {}", scenes_[s].name, e.what());
  }
  write_pooled();
}

std::vector<PooledRun> Experiment::pooled_runs(bool all) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<PooledRun> out;
  for (std::size_t s = 0; s < scenes_.size(); ++s) {
    if (!all && !scene_done_[s]) continue;
    for (std::size_t a = 0; a < presets_.size(); ++a) {
      const Group& g = group(s, a);
      for (std::size_t r = 0; r < g.results.size(); ++r) {
        PooledRun run;
        run.scene = scenes_[s].name;
        run.affordance = options_.affordances[a];
        run.replication = r + 1;
        run.seed = options_.seed + static_cast<std::int64_t>(r);
        const ReplicationResult& res = g.results[r];
        run.status = !g.errors[r].empty() ? "error" : (res.status.empty() ? "skipped" : res.status);
        run.iterations = res.iterations;
        run.curve = res.balanced_accuracy;
        run.spread = object_spread(res.target_objects, movable_[s]);
        if (res.labels_with_truth > 0) {
          run.label_agreement = static_cast<double>(res.labels_agreeing) / static_cast<double>(res.labels_with_truth);
        }
        out.push_back(std::move(run));
      }
    }
  }
  return out;
}

void Experiment::write_pooled() {
  std::lock_guard<std::mutex> lock(pooled_mutex_);
  write_pooled_runs(options_.out + "/pooled.csv", pooled_runs(false));
}

void Experiment::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    std::size_t g = 0;
    int r = 0;
    std::vector<std::size_t> scenes_done;
    const bool more = next(lock, &g, &r, &scenes_done);
    if (!scenes_done.empty()) {
      lock.unlock();
      for (std::size_t s : scenes_done) close_scene(s);
      lock.lock();
    }
    if (!more) {
      if (scenes_done.empty()) return;  // nothing left to run
      continue;
    }
    lock.unlock();
    run_one(g, r);
    lock.lock();
  }
}

void Experiment::run() {
  const std::size_t tasks = groups_.size() * static_cast<std::size_t>(options_.replications);
  const int jobs = static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(options_.jobs, tasks)));
  spdlog::info("{} scenes x {} affordances x {} replications of {} iterations on {} threads", scenes_.size(),
               presets_.size(), options_.replications, options_.iterations, jobs);
  std::vector<std::thread> threads;
  for (int j = 0; j < jobs; ++j) threads.emplace_back([this] { work(); });
  for (std::thread& t : threads) t.join();

  write_pooled();
  const std::vector<PooledRun> runs = pooled_runs(true);
  const std::vector<PooledSummary> summaries = pool(runs);
  write_pooled_summary(options_.out + "/pooled_summary.csv", summaries);
  for (const PooledSummary& s : summaries) {
    const std::string dir = options_.out + "/" + s.affordance;
    fs::create_directories(dir);
    write_pooled_curves(dir + "/pooled_curves.csv", pool_curves(runs, s.affordance, s.worst_scene));
    plot_pooled(dir + "/pooled.png", dir + "/pooled_curves.csv",
                s.affordance + ": " + std::to_string(s.scenes) + " scenes x " + std::to_string(options_.replications) +
                    " replications",
                s.worst_scene);
    spdlog::info("{}: mean over {} runs on {} scenes: {} over 1-150, {} over 1-300; worst scene {} ({})",
                 s.affordance, s.runs, s.scenes, format_figure(s.mean.mean_1_150), format_figure(s.mean.mean_1_300),
                 s.worst_scene.empty() ? "none" : s.worst_scene, format_figure(s.worst.mean_1_300));
  }
  std::string failed;
  for (const Group& g : groups_) {
    if (!g.failure.empty()) {
      failed += "\n  " + scenes_[g.scene].name + " " + options_.affordances[g.affordance] + ": " + g.failure;
    }
  }
  if (!failed.empty()) throw Error("some runs could not be built (the pooled results leave them out):" + failed);
  spdlog::info("experiment finished: {}/pooled.csv, {}/pooled_summary.csv", options_.out, options_.out);
}

std::vector<ProtocolTask> Experiment::tasks() const {
  std::vector<ProtocolTask> out;
  for (const Group& g : groups_) {
    for (int r = 0; r < options_.replications; ++r) {
      ProtocolTask t;
      t.scene = scenes_[g.scene].name;
      t.affordance = options_.affordances[g.affordance];
      t.replication = r + 1;
      t.seed = options_.seed + r;
      t.dir = group_dir(g) + "/rep" + std::to_string(r + 1);
      for (std::size_t req : requires_[g.affordance]) t.requires_.push_back(options_.affordances[req]);
      out.push_back(std::move(t));
    }
  }
  return out;
}

ReplicationResult Experiment::run_task(std::size_t index,
                                       const std::function<ReplicationResult(const std::string&)>& done) {
  const std::size_t per_group = static_cast<std::size_t>(options_.replications);
  if (index >= groups_.size() * per_group) {
    throw Error("task " + std::to_string(index) + ": the sweep has " + std::to_string(groups_.size() * per_group) +
                " tasks (0 to " + std::to_string(groups_.size() * per_group - 1) + ")");
  }
  Group& g = groups_[index / per_group];
  const int r = static_cast<int>(index % per_group);
  for (std::size_t req : requires_[g.affordance]) {
    Group& needed = group(g.scene, req);
    for (int k = 0; k < options_.replications; ++k) {
      const std::string dir = group_dir(needed) + "/rep" + std::to_string(k + 1);
      try {
        needed.results[static_cast<std::size_t>(k)] = done(dir);
      } catch (const Error& e) {
        throw Error(scenes_[g.scene].name + " " + options_.affordances[g.affordance] + " requires " +
                    options_.affordances[req] + ", which is not done: " + e.what());
      }
    }
    close_group(needed, false);
    if (!needed.failure.empty()) {
      throw Error(scenes_[g.scene].name + " " + options_.affordances[req] + " has no best model: " + needed.failure);
    }
  }
  ExperimentConfig c = config(g.scene, g.affordance);
  c.seed = static_cast<std::uint64_t>(options_.seed + r);
  c.classifier.seed = c.seed_for("classifier");
  return replicate(c, group_dir(g) + "/rep" + std::to_string(r + 1));
}

}  // namespace

std::vector<ProtocolTask> protocol_tasks(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options) {
  return Experiment(scenes, options).tasks();
}

ReplicationResult run_protocol_task(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options,
                                    std::size_t index,
                                    const std::function<ReplicationResult(const std::string& dir)>& done) {
  return Experiment(scenes, options).run_task(index, done);
}

void run_scene_experiment(const std::vector<SceneSource>& scenes, const SceneExperimentOptions& options) {
  Experiment(scenes, options).run();
}

}  // namespace affmap::server
