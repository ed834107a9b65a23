#include "server/run/sweep.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "db/store.h"
#include "db/store_copy.h"
#include "db/store_error.h"
#include "engine/core/error.h"
#include "server/run/replication_figures.h"
#include "server/version.h"

namespace affmap::server {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "affmap sweep";
constexpr int kVersion = 1;

struct Stage {
  std::string affordance;
  std::vector<std::size_t> tasks;  // indices into Plan::tasks
  std::vector<std::string> requires_;
  std::string job;  // Slurm's job id once submitted
};

struct Task {
  ProtocolTask protocol;
  std::string store;  // relative to WORK
};

struct Plan {
  std::string work;  // absolute
  std::string id, created_at, scenes_spec, binary;
  std::vector<std::string> scene_names;
  SceneExperimentOptions options;
  SlurmOptions slurm;
  std::vector<Task> tasks;
  std::vector<Stage> stages;

  std::vector<SceneSource> scenes() const {
    std::vector<SceneSource> out;
    for (const std::string& n : scene_names) out.push_back({n, "", 0, work + "/scenes/" + n + "/scene.json"});
    return out;
  }
  std::string task_name(std::size_t i) const {
    const ProtocolTask& t = tasks[i].protocol;
    return "task " + std::to_string(i) + " (" + t.scene + " " + t.affordance + " rep" + std::to_string(t.replication) +
           ")";
  }
};

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

std::string relative_to(const std::string& path, const std::string& base) {
  return fs::path(path).lexically_normal().lexically_relative(base).string();
}

std::string new_sweep_id() {
  std::random_device device;
  std::ostringstream s;
  s << std::hex;
  for (int i = 0; i < 4; ++i) s << (device() & 0xffffu);
  return s.str();
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return text;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial-" + std::to_string(getpid());
  {
    std::ofstream out(partial, std::ios::trunc);
    out << text;
    if (!out.flush()) throw Error(path + ": cannot write");
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw Error(path + ": cannot write: " + ec.message());
}

json plan_json(const Plan& p) {
  json tasks = json::array();
  for (std::size_t i = 0; i < p.tasks.size(); ++i) {
    const ProtocolTask& t = p.tasks[i].protocol;
    tasks.push_back({{"index", i},
                     {"scene", t.scene},
                     {"affordance", t.affordance},
                     {"replication", t.replication},
                     {"seed", t.seed},
                     {"dir", relative_to(t.dir, p.work)},
                     {"store", p.tasks[i].store},
                     {"requires", t.requires_}});
  }
  json stages = json::array();
  for (const Stage& s : p.stages) {
    stages.push_back({{"affordance", s.affordance}, {"tasks", s.tasks}, {"requires", s.requires_}, {"job", s.job}});
  }
  return {{"format", kFormat},
          {"version", kVersion},
          {"id", p.id},
          {"created_at", p.created_at},
          {"affmap", std::string(server::kVersion) + " (" + kRevision + ")"},
          {"binary", p.binary},
          {"scenes_spec", p.scenes_spec},
          {"scenes", p.scene_names},
          {"affordances", p.options.affordances},
          {"replications", p.options.replications},
          {"iterations", p.options.iterations},
          {"seed", p.options.seed},
          {"strategy", p.options.strategy},
          {"metrics_every", p.options.metrics_every},
          {"slurm", to_json(p.slurm)},
          {"stages", stages},
          {"tasks", tasks}};
}

void save_plan(const Plan& p) { write_atomically(p.work + "/sweep.json", plan_json(p).dump(1) + "\n"); }

Plan load_plan(const std::string& work_arg) {
  Plan p;
  p.work = absolute(work_arg);
  const std::string file = p.work + "/sweep.json";
  std::ifstream in(file);
  if (!in) throw Error(file + ": no sweep there (affmap experiment --executor slurm --work DIR plans one)");
  json j;
  try {
    j = json::parse(in);
    if (j.value("format", "") != kFormat) throw Error("not a sweep plan (its \"format\" is not \"" + std::string(kFormat) + "\")");
    if (j.value("version", 0) != kVersion) {
      throw Error("sweep plan version " + j.value("version", json()).dump() + ", this affmap reads version " +
                  std::to_string(kVersion));
    }
    p.id = j.at("id").get<std::string>();
    p.created_at = j.at("created_at").get<std::string>();
    p.binary = j.at("binary").get<std::string>();
    p.scenes_spec = j.at("scenes_spec").get<std::string>();
    p.scene_names = j.at("scenes").get<std::vector<std::string>>();
    p.options.affordances = j.at("affordances").get<std::vector<std::string>>();
    p.options.replications = j.at("replications").get<int>();
    p.options.iterations = j.at("iterations").get<std::int64_t>();
    p.options.seed = j.at("seed").get<std::int64_t>();
    p.options.strategy = j.at("strategy").get<std::string>();
    p.options.metrics_every = j.value("metrics_every", std::int64_t{0});  // plans written before it: the presets'

    p.slurm = slurm_from_json(j.at("slurm"));
    for (const json& s : j.at("stages")) {
      p.stages.push_back({s.at("affordance").get<std::string>(), s.at("tasks").get<std::vector<std::size_t>>(),
                          s.at("requires").get<std::vector<std::string>>(), s.at("job").get<std::string>()});
    }
    for (const json& t : j.at("tasks")) {
      Task task;
      task.protocol.scene = t.at("scene").get<std::string>();
      task.protocol.affordance = t.at("affordance").get<std::string>();
      task.protocol.replication = t.at("replication").get<int>();
      task.protocol.seed = t.at("seed").get<std::int64_t>();
      task.protocol.dir = absolute(p.work + "/" + t.at("dir").get<std::string>());
      task.protocol.requires_ = t.at("requires").get<std::vector<std::string>>();
      task.store = t.at("store").get<std::string>();
      p.tasks.push_back(std::move(task));
    }
    for (const Stage& s : p.stages) {
      for (std::size_t i : s.tasks) {
        if (i >= p.tasks.size()) throw Error("stage " + s.affordance + " lists task " + std::to_string(i) + ", which is not there");
      }
    }
  } catch (const json::exception& e) {
    throw Error(file + ": " + e.what());
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
  p.options.configs = p.work + "/configs";
  p.options.out = p.work;
  p.options.scenes_written = true;
  return p;
}

// ---- a task's store ---------------------------------------------------

std::string scratch_root(const SlurmOptions& slurm) {
  if (!slurm.scratch.empty()) return slurm.scratch;
  for (const char* name : {"SLURM_TMPDIR", "TMPDIR"}) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') return v;
  }
  return "/tmp";
}

std::string live_store(const Plan& p, std::size_t i) {
  const ProtocolTask& t = p.tasks[i].protocol;
  return scratch_root(p.slurm) + "/affmap-sweep-" + p.id + "/" + t.scene + "-" + t.affordance + "-rep" +
         std::to_string(t.replication) + ".db";
}

void remove_store_files(const std::string& path) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path + suffix, ec);
}

/// A store in WORK copied to this machine's temporary folder for reading
/// (SQLite never opens a file in WORK), removed when it goes.
class LocalCopy {
 public:
  explicit LocalCopy(const std::string& work_copy) {
    static std::atomic<int> counter{0};
    path_ = (fs::temp_directory_path() /
             ("affmap-sweep-read-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ".db"))
                .string();
    std::error_code ec;
    fs::copy_file(work_copy, path_, fs::copy_options::overwrite_existing, ec);
    if (ec) throw Error(work_copy + ": cannot read it: " + ec.message());
  }
  ~LocalCopy() { remove_store_files(path_); }
  LocalCopy(const LocalCopy&) = delete;
  LocalCopy& operator=(const LocalCopy&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The run of a task's store (each holds one), nullopt when it holds none.
std::optional<db::RunInfo> the_run(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  const std::unique_ptr<db::Store> store = db::Store::open_reader(path);
  const std::vector<db::RunInfo> runs = store->list_runs();
  if (runs.empty()) return std::nullopt;
  return runs.front();
}

/// Puts the furthest of the task's stores at `live`: the one already on
/// this node, or the copy in WORK (a task that ran elsewhere before).
void bring_store(const std::string& work_copy, const std::string& live) {
  std::error_code ec;
  fs::create_directories(fs::path(live).parent_path());
  if (!fs::exists(work_copy, ec)) return;
  const std::string incoming = live + ".incoming";
  remove_store_files(incoming);
  fs::copy_file(work_copy, incoming, fs::copy_options::overwrite_existing, ec);
  if (ec) throw Error(work_copy + ": cannot copy the task's store to " + incoming + ": " + ec.message());
  const std::optional<db::RunInfo> here = the_run(live);
  const std::optional<db::RunInfo> there = the_run(incoming);
  if (here && (!there || there->iteration_count <= here->iteration_count)) {
    remove_store_files(incoming);
    return;
  }
  remove_store_files(live);
  fs::rename(incoming, live);
}

/// Keeps the folder's CSVs to the iterations the store has: a process
/// killed after writing a row but before its copy reached WORK would
/// otherwise leave that row twice once the run is resumed.
void truncate_rows(const std::string& path, std::int64_t last_iteration) {
  std::ifstream in(path);
  if (!in) return;
  std::string text, line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      text += line + "\n";
      header = false;
      continue;
    }
    const std::string first = line.substr(0, line.find(','));
    if (first.empty() || first.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stoll(first) <= last_iteration) text += line + "\n";
  }
  in.close();
  write_atomically(path, text);
}

std::atomic<bool> stop_asked{false};
extern "C" void on_stop_signal(int) { stop_asked = true; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

/// Copies the live store to WORK every `every` iterations.
class StoreCopier final : public RunListener {
 public:
  StoreCopier(std::string live, std::string work_copy, int every)
      : live_(std::move(live)), work_copy_(std::move(work_copy)), every_(every) {}
  void on_iteration(const IterationReport&, const engine::explore::Explorer&) override {
    if (++seen_ % every_ != 0) return;
    try {
      db::copy_store(live_, work_copy_);
    } catch (const Error& e) {
      spdlog::warn("{}: the store's copy was not refreshed: {}", work_copy_, e.what());
    }
  }

 private:
  std::string live_, work_copy_;
  int every_;
  long seen_ = 0;
};

/// Runs (or resumes) task `i` of the plan with its store on this node's
/// scratch disk, then leaves the store's copy in WORK; returns its result.
ReplicationResult execute_task(const Plan& p, std::size_t i, const engine::explore::ExperimentConfig& config,
                               const std::string& dir) {
  const std::string live = live_store(p, i);
  const std::string work_copy = p.work + "/" + p.tasks[i].store;
  bring_store(work_copy, live);
  HeadlessOptions h;
  h.plain_progress = true;
  h.db_path = live;
  h.tags = {"sweep:" + p.id};
  h.stop_requested = [] { return stop_asked.load(); };
  const int every = p.slurm.sync_every;
  h.listeners.push_back([live, work_copy, every](const OpenedRun&) -> std::unique_ptr<RunListener> {
    return std::make_unique<StoreCopier>(live, work_copy, every);
  });
  const std::optional<db::RunInfo> existing = the_run(live);
  if (!existing) {
    spdlog::info("{}: starting; store {}", p.task_name(i), live);
    run_to_folder(config, RobotChoice{}, p.options.configs, dir, h);
  } else if (existing->status != db::RunStatus::finished && existing->status != db::RunStatus::failed) {
    spdlog::info("{}: resuming at iteration {} ({}); store {}", p.task_name(i), existing->iteration_count + 1,
                 db::to_string(existing->status), live);
    truncate_rows(dir + "/metrics.csv", existing->iteration_count);
    truncate_rows(dir + "/samples.csv", existing->iteration_count);
    resume_run(live, existing->id, 0, dir, h);
  } else {
    spdlog::info("{}: already {}", p.task_name(i), db::to_string(existing->status));
  }
  db::copy_store(live, work_copy);
  const std::unique_ptr<db::Store> store = db::Store::open_reader(live);
  const std::optional<db::RunInfo> run = the_run(live);
  if (!run) throw Error(p.task_name(i) + ": its store holds no run after it ran");
  return stored_result(*store, run->id, dir);
}

/// The result of a done task (finished or failed), read from its copy in
/// WORK (copied to local disk first: SQLite does not read over NFS either).
/// @throw affmap::Error saying how far it is when it is not done
ReplicationResult done_result(const Plan& p, std::size_t i) {
  const std::string work_copy = p.work + "/" + p.tasks[i].store;
  std::error_code ec;
  if (!fs::exists(work_copy, ec)) throw Error(p.task_name(i) + " has not run (no " + work_copy + ")");
  const LocalCopy local(work_copy);
  const std::optional<db::RunInfo> run = the_run(local.path());
  if (!run) throw Error(p.task_name(i) + ": its store holds no run yet");
  if (run->status != db::RunStatus::finished && run->status != db::RunStatus::failed) {
    throw Error(p.task_name(i) + " is " + std::string(db::to_string(run->status)) + " at iteration " +
                std::to_string(run->iteration_count) + " of " + std::to_string(p.options.iterations));
  }
  const std::unique_ptr<db::Store> store = db::Store::open_reader(local.path());
  return stored_result(*store, run->id, p.tasks[i].protocol.dir);
}

std::map<std::string, std::size_t> tasks_by_dir(const Plan& p) {
  std::map<std::string, std::size_t> out;
  for (std::size_t i = 0; i < p.tasks.size(); ++i) out[p.tasks[i].protocol.dir] = i;
  return out;
}

std::size_t task_of(const std::map<std::string, std::size_t>& by_dir, const std::string& dir) {
  const auto at = by_dir.find(absolute(dir));
  if (at == by_dir.end()) throw Error(dir + ": not a task of this sweep");
  return at->second;
}

std::string fixed(std::optional<double> v) {
  if (!v) return "-";
  char text[16];
  std::snprintf(text, sizeof(text), "%.3f", *v);
  return text;
}

}  // namespace

void plan_sweep(const std::string& scenes_spec, const std::vector<SceneSource>& scenes,
                const SceneExperimentOptions& options, const SlurmOptions& slurm, const std::string& binary,
                const std::string& work_arg) {
  slurm.validate();
  Plan p;
  p.work = absolute(work_arg);
  std::error_code ec;
  if (fs::exists(p.work, ec) && !fs::is_empty(p.work, ec)) {
    throw Error(p.work + " is not empty: a sweep is planned in a new folder (affmap experiment --progress " + p.work +
                " shows a sweep already there)");
  }
  fs::create_directories(p.work + "/configs");
  fs::create_directories(p.work + "/slurm/logs");
  for (const auto& entry : fs::directory_iterator(options.configs)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      fs::copy_file(entry.path(), p.work + "/configs/" + entry.path().filename().string());
    }
  }
  p.id = new_sweep_id();
  p.created_at = utc_now();
  p.scenes_spec = scenes_spec;
  p.binary = absolute(binary);
  p.slurm = slurm;
  p.options = options;
  p.options.configs = p.work + "/configs";
  p.options.out = p.work;
  p.options.scenes_written = false;
  p.options.runner = nullptr;
  for (ProtocolTask& t : protocol_tasks(scenes, p.options)) {
    Task task;
    task.store = "stores/" + t.scene + "/" + t.affordance + "-rep" + std::to_string(t.replication) + ".db";
    t.dir = absolute(t.dir);
    task.protocol = std::move(t);
    p.tasks.push_back(std::move(task));
  }
  for (const SceneSource& s : scenes) p.scene_names.push_back(s.name);
  for (const std::string& a : options.affordances) {
    Stage stage;
    stage.affordance = a;
    for (std::size_t i = 0; i < p.tasks.size(); ++i) {
      if (p.tasks[i].protocol.affordance == a) {
        stage.tasks.push_back(i);
        if (stage.requires_.empty()) stage.requires_ = p.tasks[i].protocol.requires_;
      }
    }
    const std::string command = shell_quote(p.binary) + " experiment --task " + shell_quote(p.work) + " --stage " +
                                shell_quote(a) + " --index \"$SLURM_ARRAY_TASK_ID\"";
    write_atomically(p.work + "/slurm/" + a + ".sbatch",
                     job_array_script("affmap-" + a, static_cast<int>(stage.tasks.size()),
                                      p.work + "/slurm/logs/" + a + "-%a.log", p.slurm, command));
    p.stages.push_back(std::move(stage));
  }
  save_plan(p);
  spdlog::info("sweep {} planned in {}: {} tasks in {} stages", p.id, p.work, p.tasks.size(), p.stages.size());
}

void submit_sweep(const std::string& work, bool dry_run, std::ostream& out) {
  Plan p = load_plan(work);
  std::map<std::string, std::string> jobs;
  for (Stage& s : p.stages) {
    const std::string script = p.work + "/slurm/" + s.affordance + ".sbatch";
    std::vector<std::string> after;
    for (const std::string& r : s.requires_) after.push_back(dry_run ? "$" + r + "_job" : jobs.at(r));
    if (dry_run) {
      std::ifstream in(script);
      out << "# " << script << "\n" << in.rdbuf() << "\n";
      out << "# submitted as: sbatch --parsable";
      if (!after.empty()) {
        out << " --dependency=afterok";
        for (const std::string& a : after) out << ":" << a;
        out << " --kill-on-invalid-dep=yes";
      }
      out << " " << script << "\n\n";
      jobs[s.affordance] = "$" + s.affordance + "_job";
      continue;
    }
    if (!s.job.empty()) throw Error("stage " + s.affordance + " was submitted already (job " + s.job + ")");
    s.job = sbatch(script, after);
    jobs[s.affordance] = s.job;
    save_plan(p);
    out << "stage " << s.affordance << ": job " << s.job << ", " << s.tasks.size() << " tasks"
        << (after.empty() ? "" : ", after job" + std::string(after.size() > 1 ? "s " : " ")) ;
    for (std::size_t k = 0; k < after.size(); ++k) out << (k ? ", " : "") << after[k];
    out << "\n";
  }
  if (!dry_run) {
    out << "follow it with: affmap experiment --progress " << p.work << "\n"
        << "when it is done: affmap experiment --collect " << p.work << "\n";
  }
}

int run_sweep_task(const std::string& work, const std::string& stage_name, int index) {
  Plan p = load_plan(work);
  const Stage* stage = nullptr;
  for (const Stage& s : p.stages) {
    if (s.affordance == stage_name) stage = &s;
  }
  if (stage == nullptr) throw Error("the sweep in " + p.work + " has no stage " + stage_name);
  if (index < 0 || static_cast<std::size_t>(index) >= stage->tasks.size()) {
    throw Error("stage " + stage_name + " has tasks 0 to " + std::to_string(stage->tasks.size() - 1) + ", not " +
                std::to_string(index));
  }
  const std::size_t i = stage->tasks[static_cast<std::size_t>(index)];
  install_stop_handlers();
  SceneExperimentOptions options = p.options;
  options.jobs = 1;
  options.runner = [&p, i](const engine::explore::ExperimentConfig& config, const std::string& dir) {
    return execute_task(p, i, config, dir);
  };
  const std::map<std::string, std::size_t> by_dir = tasks_by_dir(p);
  const ReplicationResult result = run_protocol_task(
      p.scenes(), options, i, [&](const std::string& dir) { return done_result(p, task_of(by_dir, dir)); });
  spdlog::info("{}: {} at iteration {}", p.task_name(i), result.status, result.iterations);
  return result.status == "finished" ? 0 : 1;
}

void print_sweep_progress(const std::string& work, std::ostream& out) {
  const Plan p = load_plan(work);
  std::vector<std::string> jobs;
  std::map<std::pair<std::string, int>, std::size_t> element;  // (job, array index) → task
  for (const Stage& s : p.stages) {
    if (s.job.empty()) continue;
    jobs.push_back(s.job);
    for (std::size_t k = 0; k < s.tasks.size(); ++k) element[{s.job, static_cast<int>(k)}] = s.tasks[k];
  }
  std::map<std::size_t, std::string> queued;
  bool queue_read = jobs.empty();
  if (!jobs.empty()) {
    try {
      for (const auto& [key, state] : queue_states(jobs)) {
        if (const auto at = element.find(key); at != element.end()) queued[at->second] = state;
      }
      queue_read = true;
    } catch (const Error& e) {
      out << "(Slurm's queue not read: " << e.what() << ")\n";
    }
  }
  std::map<std::string, int> counts;
  char line[256];
  std::snprintf(line, sizeof(line), "%-5s %-16s %-10s %-4s %-5s %-12s %-9s %-7s %-7s\n", "TASK", "SCENE", "AFFORDANCE",
                "REP", "SEED", "STATE", "ITER", "AT 150", "LAST");
  out << "sweep " << p.id << " in " << p.work << " (" << p.scenes_spec << ", " << p.tasks.size() << " tasks)\n" << line;
  for (std::size_t i = 0; i < p.tasks.size(); ++i) {
    const ProtocolTask& t = p.tasks[i].protocol;
    std::string state = "not started";
    std::int64_t iterations = 0;
    std::optional<double> at_150, last;
    const std::string work_copy = p.work + "/" + p.tasks[i].store;
    std::error_code ec;
    if (fs::exists(work_copy, ec)) {
      try {
        const LocalCopy local(work_copy);
        if (const std::optional<db::RunInfo> run = the_run(local.path())) {
          state = std::string(db::to_string(run->status));
          const std::unique_ptr<db::Store> store = db::Store::open_reader(local.path());
          const ReplicationResult r = stored_result(*store, run->id, t.dir);
          iterations = r.iterations;
          if (r.balanced_accuracy.size() >= 150) at_150 = r.balanced_accuracy[149];
          if (!r.balanced_accuracy.empty()) last = r.balanced_accuracy.back();
        }
      } catch (const std::exception& e) {
        state = "unreadable";
        spdlog::warn("{}: {}", work_copy, e.what());
      }
    }
    if (const auto q = queued.find(i); q != queued.end()) {
      std::string s = q->second;
      for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      state = s;
    }
    // In the queue: Slurm's word; out of it: the store's (a run left
    // running, stopped or interrupted there was stopped or killed).
    std::string group = state;
    if (state == "pending" || state == "running" || state == "finished") {
    } else if (state == "completing" || state == "configuring") {
      group = "running";
    } else if (state == "not started") {
      // Submitted, not in the queue, no store: it never ran (cancelled
      // while pending, or its dependency failed).
      group = jobs.empty() ? "not submitted" : queue_read ? "failed" : "pending";
      if (!jobs.empty() && queue_read) state = "never ran";
    } else {
      group = "failed";
    }
    ++counts[group];
    std::snprintf(line, sizeof(line), "%-5zu %-16s %-10s %-4d %-5lld %-12s %4lld/%-4lld %-7s %-7s\n", i, t.scene.c_str(),
                  t.affordance.c_str(), t.replication, static_cast<long long>(t.seed), state.c_str(),
                  static_cast<long long>(iterations), static_cast<long long>(p.options.iterations),
                  fixed(at_150).c_str(), fixed(last).c_str());
    out << line;
  }
  out << "finished " << counts["finished"] << ", running " << counts["running"] << ", pending " << counts["pending"]
      << ", failed or stopped " << counts["failed"];
  if (counts["not submitted"] > 0) out << ", not submitted " << counts["not submitted"];
  out << " (the store's copy in WORK is refreshed every " << p.slurm.sync_every << " iterations)\n";
}

void collect_sweep(const std::string& work, int jobs, const std::string& lab_db) {
  const Plan p = load_plan(work);
  std::vector<std::string> submitted;
  for (const Stage& s : p.stages) {
    if (!s.job.empty()) submitted.push_back(s.job);
  }
  if (!submitted.empty()) {
    std::map<std::pair<std::string, int>, std::string> queued;
    try {
      queued = queue_states(submitted);
    } catch (const Error& e) {
      spdlog::warn("Slurm's queue not read ({}): collecting as if no task of the sweep were still queued", e.what());
    }
    if (!queued.empty()) {
      throw Error(std::to_string(queued.size()) + " tasks of the sweep are still queued or running (affmap experiment "
                  "--progress " + p.work + "): wait for them, or scancel them, then collect");
    }
  }
  const std::map<std::string, std::size_t> by_dir = tasks_by_dir(p);
  install_stop_handlers();
  SceneExperimentOptions options = p.options;
  options.jobs = std::max(1, jobs);
  options.runner = [&p, &by_dir](const engine::explore::ExperimentConfig& config, const std::string& dir) {
    const std::size_t i = task_of(by_dir, dir);
    try {
      return done_result(p, i);
    } catch (const Error& e) {
      spdlog::info("{}", e.what());
    }
    ReplicationResult r = execute_task(p, i, config, dir);
    if (r.status != "finished" && r.status != "failed") {
      throw Error(p.task_name(i) + " did not finish here either: " + r.status + " at iteration " +
                  std::to_string(r.iterations));
    }
    return r;
  };
  run_scene_experiment(p.scenes(), options);
  if (lab_db.empty()) return;
  const std::unique_ptr<db::Store> lab = db::Store::open(lab_db);
  int imported = 0, skipped = 0;
  for (std::size_t i = 0; i < p.tasks.size(); ++i) {
    const LocalCopy local(p.work + "/" + p.tasks[i].store);
    for (const db::ImportedRun& r : lab->import_runs(local.path(), "sweep:" + p.id, p.work + "/" + p.tasks[i].store)) {
      (r.id ? imported : skipped)++;
    }
  }
  spdlog::info("{} runs of the sweep imported into {} ({} imported before)", imported, lab_db, skipped);
}

}  // namespace affmap::server
