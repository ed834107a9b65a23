#include "server/live/run_manager.h"

#include "server/live/client_paths.h"
#include "server/live/presets.h"
#include "server/live/requirements.h"
#include "server/live/run_registry.h"
#include "server/live/run_manager_parts.h"
#include "server/live/stored_maps.h"
#include "server/live/command_error.h"

#include <chrono>
#include <filesystem>
#include <set>

#include <spdlog/spdlog.h>

#include "engine/explore/experiment_config.h"
#include "server/live/records_json.h"
#include "server/run/open_run.h"
#include "server/run/run_builder.h"
#include "server/run/store_listener.h"

namespace affmap::server::live {

// ---- construction ------------------------------------------------------------

RunManager::RunManager(ManagerOptions options, Hub& hub) : options_(std::move(options)), hub_(hub) {
  options_.live_map.validate();
  options_.data_roots = resolved_data_roots(
      options_.data_roots.empty() ? default_data_roots(options_.db_path) : options_.data_roots);
  writer_ = db::Store::open(options_.db_path);
  for (db::RunId id : writer_->interrupted_at_open()) {
    spdlog::warn("run {} was interrupted (its process is gone): resume it to continue", id);
  }
  presets_ = std::make_unique<const Presets>(options_.presets_dir);
  registry_ = std::make_unique<RunRegistry>();
  registry_->load(*writer_);
  if (options_.owner_check_s > 0) sweeper_ = std::thread([this] { sweep_owners_until_shutdown(); });
}

RunManager::~RunManager() { shutdown(); }

void RunManager::shutdown() {
  std::map<std::int64_t, std::shared_ptr<Live>> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    shut_down_ = true;
    live = live_;
  }
  sweep_cv_.notify_all();
  if (sweeper_.joinable()) sweeper_.join();
  for (auto& [id, l] : live) {
    {
      std::lock_guard<std::mutex> lock(l->m);
      l->shutdown = true;
    }
    l->cv.notify_all();
  }
  for (auto& [id, l] : live) {
    if (l->thread.joinable()) l->thread.join();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  live_.clear();
}

// ---- reads ---------------------------------------------------------------------

const nlohmann::json& RunManager::presets() const { return presets_->listing(); }

nlohmann::json RunManager::summary_locked(const Entry& e) const {
  LiveStatus status;
  auto it = live_.find(e.info.id);
  if (it != live_.end()) {
    Live& l = *it->second;
    std::lock_guard<std::mutex> lock(l.m);
    const bool running = e.info.status == RunStatus::running;
    status.live = l.state != Live::State::done && (running || e.info.status == RunStatus::paused);
    if (status.live && l.awaiting && running) status.status = "awaiting_label";
    if (status.live && l.awaiting) {
      status.awaiting = {{"iteration", e.info.iteration_count + 1}, {"action", e.last_action}};
    }
    if (status.live && l.stop_requested) status.pending = "stop";
    else if (status.live && l.pause_requested && running) status.pending = "pause";
  }
  return run_summary(e, status);
}

std::shared_ptr<const std::string> RunManager::runs_body() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return registry_->listing([this](const Entry& e) { return summary_locked(e); });
}

std::vector<nlohmann::json> RunManager::summaries() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return registry_->summaries([this](const Entry& e) { return summary_locked(e); });
}

nlohmann::json RunManager::summary(std::int64_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return summary_locked(registry_->at(id));
}

nlohmann::json RunManager::details(std::int64_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const Entry& e = registry_->at(id);
  nlohmann::json out = summary_locked(e);
  out["config"] = e.experiment;
  out["last_action"] = e.last_action;
  out["affordances"] = e.affordances;
  return out;
}

std::shared_ptr<const MapSource> RunManager::latest_maps(std::int64_t id) const {
  std::int64_t iterations = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry& e = registry_->at(id);
    if (e.maps || e.info.iteration_count == 0 || e.maps_unavailable) return e.maps;
    iterations = e.info.iteration_count;
  }
  // A run that has not iterated in this server's life: its last kept scene,
  // scored by its last classifier (once; then cached like a live map).
  std::shared_ptr<const MapSource> maps;
  try {
    maps = stored_run_maps(options_.db_path, id, iterations);
  } catch (const std::exception& e) {
    spdlog::warn("run {}: no map from its stored scenes: {}", id, e.what());
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Entry* e = registry_->find(id);
  if (!e) return nullptr;
  if (!e->maps) {
    e->maps = maps;
    e->maps_unavailable = !maps;
  }
  return e->maps;
}

std::size_t RunManager::run_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return registry_->size();
}

std::size_t RunManager::live_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t n = 0;
  for (const auto& [id, l] : live_) {
    std::lock_guard<std::mutex> llock(l->m);
    n += l->state != Live::State::done ? 1 : 0;
  }
  return n;
}

// ---- publishing -------------------------------------------------------------------

void RunManager::refresh(std::int64_t id, db::Store& store, bool status_changed) {
  db::RunInfo info = store.run(id);
  info.config = nullptr;
  nlohmann::json summary;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry* e = registry_->find(id);
    if (!e) return;  // deleted meanwhile
    e->info = std::move(info);
    registry_->changed();
    summary = summary_locked(*e);
  }
  hub_.state(id, summary, status_changed);
  publish_events(id, store);
}

void RunManager::publish_events(std::int64_t id, db::Store& store) {
  std::lock_guard<std::mutex> events_lock(events_mutex_);
  std::int64_t after = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry* e = registry_->find(id);
    if (!e) return;
    after = e->last_event;
  }
  const auto events = store.events(id, after);
  if (events.empty()) return;
  nlohmann::json out = nlohmann::json::array();
  for (const db::StoredEvent& e : events) out.push_back(event_json(e));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Entry* e = registry_->find(id)) e->last_event = events.back().id;
  }
  hub_.events(id, out);
}

// ---- creating runs ----------------------------------------------------------------

nlohmann::json RunManager::create(const CreateRequest& request, const std::string& origin) {
  const std::optional<std::string>& preset = request.preset;
  // The files the client's part of the config names, checked before any is read.
  nlohmann::json client_config = request.config;
  confine_client_paths(client_config, options_.data_roots);
  const nlohmann::json* overrides = client_config.is_null() ? nullptr : &client_config;
  const std::optional<std::string>& name = request.name;
  const auto& tags = request.tags;
  const std::optional<std::string>& notes = request.notes;
  const bool start_now = request.start;
  nlohmann::json config_json;
  if (preset) {
    config_json = presets_->config(*preset);
    if (overrides) config_json.merge_patch(*overrides);
  } else if (overrides) {
    config_json = *overrides;
  } else {
    throw invalid_field("config", "give a preset, a config, or both (the config then overrides the preset)");
  }
  engine::explore::ExperimentConfig config;
  try {
    config = engine::explore::experiment_from_json(config_json);
  } catch (const Error& e) {
    throw invalid_field("config", e.what());
  }
  RequirementSources sources;
  sources.run = [this](std::int64_t run) -> std::optional<RequirementSources::RunFacts> {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry* e = registry_->find(run);
    if (!e) return std::nullopt;
    return RequirementSources::RunFacts{
        e->affordance, e->experiment.value("affordance", nlohmann::json::object()).value("colour", "")};
  };
  sources.model = [this](std::int64_t run) {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    return writer_->load_resume(run).model;
  };
  sources.presets = &presets_->configs();
  std::vector<RequirementModel> required =
      resolve_requirements(request.requirements, config.affordance.requires_, sources);
  std::vector<engine::explore::Requirement> requirements;
  nlohmann::json colours = nlohmann::json::object();
  for (const RequirementModel& r : required) {
    requirements.push_back(r.requirement);
    colours[r.requirement.name] = r.colour;
  }
  // Build it once now, so that a config the robot or perception rejects is
  // a 400 here rather than a failed run later.
  try {
    build_run(config, options_.robot, requirements);
  } catch (const Error& e) {
    throw invalid_field("config", e.what());
  }
  db::NewRun run;
  run.name = name.value_or(config.name.empty() ? config.affordance.name : config.name);
  run.config = stored_run_config(config, options_.robot, requirements);
  run.config["required_colours"] = colours;
  run.tags = tags.value_or(std::vector<std::string>{});
  run.notes = notes.value_or("");
  run.code_version = options_.code_version;
  db::RunId id = 0;
  {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    id = writer_->create_run(run, command_origin(origin));
    if (preset) writer_->add_event(id, {command_origin(origin), "command", {{"command", "create"}, {"preset", *preset}}, std::nullopt});
  }
  std::unique_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    e = std::make_unique<Entry>(RunEntry::of_record(writer_->run(id)));
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    registry_->add(id, std::move(e));
  }
  {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    refresh(id, *writer_, true);
  }
  if (start_now) return start(id, origin, "");
  return summary(id);
}

// ---- commands ------------------------------------------------------------------------

void RunManager::reap_locked() {
  for (auto it = live_.begin(); it != live_.end();) {
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(it->second->m);
      done = it->second->state == Live::State::done;
    }
    if (done) {
      if (it->second->thread.joinable()) it->second->thread.join();
      it = live_.erase(it);
    } else {
      ++it;
    }
  }
}

void RunManager::spawn(std::int64_t id) {
  // Called with mutex_ held, after begin_run made the run ours.
  auto live = std::make_shared<Live>();
  live->id = id;
  live_[id] = live;
  registry_->changed();
  live->thread = std::thread([this, live] { work(live); });
}

void RunManager::require_robot_free_locked(std::int64_t id) const {
  // Each simulated or replayed run has a world of its own; any other robot
  // is one physical machine, which one run at a time may drive.
  if (options_.robot.kind != RobotChoice::Kind::ros) return;
  for (const auto& [other, l] : live_) {
    std::lock_guard<std::mutex> lock(l->m);
    if (other != id && l->state != Live::State::done) {
      throw conflict("the robot (" + to_string(options_.robot) + ") is driven by run " + std::to_string(other) +
                     ": pause does not release it; stop that run first");
    }
  }
}

void RunManager::begin(std::int64_t id, const std::string& who, const std::string& command,
                       const std::string& reason) {
  // The store's begin_run runs outside mutex_ (lock order: writer, then
  // mutex_); `busy` keeps other commands off the run meanwhile.
  std::exception_ptr error;
  try {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    writer_->begin_run(id, who);
    if (!reason.empty()) {
      writer_->add_event(id, {who, "command", {{"command", command}, {"reason", reason}}, std::nullopt});
    }
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    registry_->at(id).busy = false;
    if (!error) spawn(id);
  }
  if (error) std::rethrow_exception(error);
  std::lock_guard<std::mutex> wlock(writer_mutex_);
  refresh(id, *writer_, true);
}

nlohmann::json RunManager::start(std::int64_t id, const std::string& origin, const std::string& reason) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shut_down_) throw shutting_down();
    reap_locked();
    Entry& e = registry_->at(id);
    if (live_.count(id)) throw conflict("run " + std::to_string(id) + " is already live");
    if (e.busy) throw conflict("run " + std::to_string(id) + " is busy with another command; try again");
    if (e.info.status != RunStatus::created) {
      throw conflict("run " + std::to_string(id) + " is " + std::string(db::to_string(e.info.status)) +
                     (db::can_begin(e.info.status) ? ": resume it" : ": it cannot start again"));
    }
    require_robot_free_locked(id);
    e.busy = true;
  }
  begin(id, command_origin(origin), "start", reason);
  return summary(id);
}

void RunManager::recheck_owners() {
  std::vector<std::pair<std::int64_t, RunStatus>> foreign;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    registry_->for_each([&](std::int64_t id, const Entry& e) {
      if (!live_.count(id) && e.info.status == RunStatus::running) foreign.emplace_back(id, e.info.status);
    });
  }
  if (foreign.empty()) return;
  std::lock_guard<std::mutex> wlock(writer_mutex_);
  for (db::RunId marked : writer_->sweep_interrupted()) {
    spdlog::warn("run {}: its process is gone; marked interrupted", marked);
  }
  // Another server may have marked, resumed or finished it meanwhile.
  for (const auto& [id, status] : foreign) {
    const std::optional<db::RunInfo> now = writer_->find_run(id);
    if (now && now->status != status) refresh(id, *writer_, true);
  }
}

void RunManager::recheck_owner(std::int64_t id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry* e = registry_->find(id);
    if (!e || live_.count(id) || e->info.status != RunStatus::running) return;
  }
  recheck_owners();
  std::lock_guard<std::mutex> wlock(writer_mutex_);
  refresh(id, *writer_, true);
}

void RunManager::sweep_owners_until_shutdown() {
  const auto period = std::chrono::duration<double>(options_.owner_check_s);
  std::unique_lock<std::mutex> lock(mutex_);
  while (!sweep_cv_.wait_for(lock, period, [this] { return shut_down_; })) {
    lock.unlock();
    try {
      recheck_owners();
    } catch (const std::exception& e) {
      spdlog::warn("checking the owners of running runs failed: {}", e.what());
    }
    lock.lock();
  }
}

void RunManager::resume(std::int64_t id, const std::string& origin, const std::string& reason, Reply reply) {
  const std::string who = command_origin(origin);
  recheck_owner(id);
  std::shared_ptr<Live> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shut_down_) throw shutting_down();
    reap_locked();
    Entry& e = registry_->at(id);
    auto it = live_.find(id);
    if (it != live_.end()) {
      live = it->second;
    } else {
      if (e.busy) throw conflict("run " + std::to_string(id) + " is busy with another command; try again");
      if (e.info.status == RunStatus::created) throw conflict("run " + std::to_string(id) + " is created: start it");
      if (!db::can_begin(e.info.status)) {
        throw conflict("run " + std::to_string(id) + " is " + std::string(db::to_string(e.info.status)) +
                       " and cannot be resumed");
      }
      require_robot_free_locked(id);
      e.busy = true;
    }
  }
  if (!live) {
    begin(id, who, "resume", reason);
    reply(summary(id), nullptr);
    return;
  }
  // A live run: its worker resumes it between iterations (or cancels a
  // pause not yet effective).
  {
    std::lock_guard<std::mutex> llock(live->m);
    if (live->state == Live::State::ending || live->state == Live::State::done || live->stop_requested) {
      throw conflict("run " + std::to_string(id) + " is ending");
    }
    if (live->state != Live::State::paused && !live->pause_requested) {
      throw conflict("run " + std::to_string(id) + " is not paused");
    }
    Live* l = live.get();
    live->commands.push_back({[this, id, who, reason, l](db::Store& store, Run& run) -> nlohmann::json {
                                std::unique_lock<std::mutex> state_lock(l->m);
                                if (l->state == Live::State::paused) {
                                  state_lock.unlock();
                                  store.set_status(id, RunStatus::running, who, reason);
                                  state_lock.lock();
                                  l->state = Live::State::running;
                                  l->awaiting_since = Clock::now();
                                  const bool awaiting = l->awaiting;
                                  state_lock.unlock();
                                  refresh(id, store, true);
                                  // Waiting for a label again: every session is asked again.
                                  if (awaiting) announce_awaiting(id, run.explorer().iteration() + 1);
                                } else if (l->pause_requested) {
                                  l->pause_requested = false;
                                  state_lock.unlock();
                                  store.add_event(id, {who, "command", {{"command", "resume"}, {"cancels", "pause"}},
                                                       std::nullopt});
                                  refresh(id, store, true);
                                } else {
                                  throw conflict("run " + std::to_string(id) + " is not paused");
                                }
                                return nullptr;
                              },
                              std::move(reply)});
  }
  live->cv.notify_all();
}

std::pair<std::shared_ptr<RunManager::Live>, std::string> RunManager::live_run(std::int64_t id,
                                                                             const std::string& not_live) {
  // A `running` run this server does not drive: its owner is checked first,
  // so that a refusal names what the run is (interrupted, when it is gone).
  recheck_owner(id);
  std::lock_guard<std::mutex> lock(mutex_);
  const Entry& e = registry_->at(id);
  std::string status(db::to_string(e.info.status));
  auto it = live_.find(id);
  // A run whose record says it ended is over even while its worker still
  // winds down (the status is stored before the worker leaves).
  const bool ended = e.info.status == db::RunStatus::finished || e.info.status == db::RunStatus::stopped ||
                     e.info.status == db::RunStatus::failed;
  if (it == live_.end() || ended) throw conflict("run " + std::to_string(id) + " is " + status + not_live);
  return {it->second, std::move(status)};
}

nlohmann::json RunManager::pause(std::int64_t id, const std::string& origin, const std::string& reason) {
  const std::string who = command_origin(origin);
  auto [live, status_text] = live_run(id, ", not running");
  {
    std::lock_guard<std::mutex> llock(live->m);
    if (live->state == Live::State::ending || live->state == Live::State::done || live->stop_requested) {
      throw conflict("run " + std::to_string(id) + " is " + status_text);
    }
    if (live->state == Live::State::paused) throw conflict("run " + std::to_string(id) + " is already paused");
    if (live->pause_requested) throw conflict("run " + std::to_string(id) + " is already pausing");
    live->pause_requested = true;
    live->pause_origin = who;
    live->pause_reason = reason;
  }
  live->cv.notify_all();
  {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    writer_->add_event(id, {who, "command", {{"command", "pause"}, {"reason", reason}}, std::nullopt});
    refresh(id, *writer_, true);
  }
  return summary(id);
}

nlohmann::json RunManager::stop(std::int64_t id, const std::string& origin, const std::string& reason) {
  const std::string who = command_origin(origin);
  auto [live, status_text] = live_run(id, ", not live");
  {
    std::lock_guard<std::mutex> llock(live->m);
    if (live->state == Live::State::ending || live->state == Live::State::done) {
      throw conflict("run " + std::to_string(id) + " is " + status_text);
    }
    if (live->stop_requested) throw conflict("run " + std::to_string(id) + " is already stopping");
    live->stop_requested = true;
    live->stop_origin = who;
    live->stop_reason = reason;
    // A robot's action in flight is abandoned (the iteration records a failed
    // action); pause, by contrast, lets it complete.
    if (live->robot) live->robot->cancel();
  }
  live->cv.notify_all();
  {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    writer_->add_event(id, {who, "command", {{"command", "stop"}, {"reason", reason}}, std::nullopt});
    refresh(id, *writer_, true);
  }
  return summary(id);
}

nlohmann::json RunManager::annotate(std::int64_t id, const std::optional<std::string>& name,
                                    const std::optional<std::vector<std::string>>& tags,
                                    const std::optional<std::string>& notes, const std::string& origin) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    registry_->at(id);
  }
  std::lock_guard<std::mutex> wlock(writer_mutex_);
  if (name) writer_->rename_run(id, *name, command_origin(origin));
  if (tags || notes) writer_->annotate(id, tags, notes, command_origin(origin));
  refresh(id, *writer_, true);
  return summary(id);
}

void RunManager::label(std::int64_t id, core::Label answer, const std::string& origin, Reply reply) {
  recheck_owner(id);
  std::shared_ptr<Live> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = registry_->at(id);
    auto it = live_.find(id);
    if (it == live_.end()) {
      throw conflict("run " + std::to_string(id) + " is " + std::string(db::to_string(e.info.status)) +
                     " and awaits no label");
    }
    live = it->second;
  }
  {
    std::lock_guard<std::mutex> llock(live->m);
    if (!live->awaiting || live->state == Live::State::ending || live->state == Live::State::done) {
      throw conflict("run " + std::to_string(id) + " awaits no label");
    }
    const std::string who = command_origin(origin);
    live->commands.push_back({[id, answer, who](db::Store& store, Run& run) -> nlohmann::json {
                                if (!run.awaiting_label()) {
                                  throw conflict("run " + std::to_string(id) + " awaits no label");
                                }
                                store.add_event(id, {who, "command",
                                                     {{"command", "label"}, {"label", core::to_string(answer)}},
                                                     run.explorer().iteration() + 1});
                                run.label(answer);
                                return nullptr;
                              },
                              std::move(reply)});
  }
  live->cv.notify_all();
}

void RunManager::relabel(std::int64_t id, std::int64_t iteration, core::Label label, const std::string& who,
                         const std::string& reason, Reply reply) {
  auto correct = [this, id, iteration, label, who, reason](db::Store& store) {
    std::optional<db::StoredSample> sample;
    for (db::StoredSample& s : store.samples(id, iteration)) {
      if (s.iteration == iteration) sample = std::move(s);
      break;
    }
    if (!sample) {
      throw not_found("run " + std::to_string(id) + " has no sample at iteration " +
                           std::to_string(iteration));
    }
    if (sample->record.sample.label == label) {
      throw conflict("the sample of iteration " + std::to_string(iteration) + " is already labelled " +
                     std::string(core::to_string(label)));
    }
    return std::make_pair(sample->id, store.relabel_sample(id, sample->id, label, who, reason));
  };
  auto answer = [this, id, iteration](db::Store& store) {
    nlohmann::json sample = nullptr;
    std::set<db::SampleId> corrected;
    for (const db::LabelCorrection& c : store.label_history(id)) corrected.insert(c.sample_id);
    for (const db::StoredSample& s : store.samples(id, iteration)) {
      if (s.iteration == iteration) sample = sample_json(s, corrected);
      break;
    }
    refresh(id, store, false);
    return nlohmann::json{{"sample", sample}, {"run", summary(id)}};
  };
  std::shared_ptr<Live> live;
  // A worker that is winding down (its record already says how the run
  // ended: the status is stored before the worker leaves, and a command
  // queued then would be refused) takes no command: wait for it, then
  // correct the idle run.
  for (int attempt = 0;; ++attempt) {
    bool ended = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reap_locked();
      Entry& e = registry_->at(id);
      ended = e.info.status == db::RunStatus::finished || e.info.status == db::RunStatus::stopped ||
              e.info.status == db::RunStatus::failed;
      auto it = live_.find(id);
      if (it != live_.end()) {
        live = it->second;
      } else {
        live = nullptr;
        if (e.busy) throw conflict("run " + std::to_string(id) + " is being relabelled");
        e.busy = true;
      }
    }
    if (!live) break;
    std::unique_lock<std::mutex> llock(live->m);
    const bool ending = ended || live->state == Live::State::ending || live->state == Live::State::done;
    if (!ending) break;
    if (attempt > 0 || !live->cv.wait_for(llock, kEndingWait, [&] { return live->state == Live::State::done; })) {
      throw conflict("run " + std::to_string(id) + " is ending; try again");
    }
  }
  if (!live) {
    // An idle run: corrected here, on the manager's connection.
    nlohmann::json result;
    std::exception_ptr error;
    try {
      std::lock_guard<std::mutex> wlock(writer_mutex_);
      correct(*writer_);
      result = answer(*writer_);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      registry_->at(id).busy = false;
    }
    reply(std::move(result), error);
    return;
  }
  {
    std::lock_guard<std::mutex> llock(live->m);
    if (live->state == Live::State::ending || live->state == Live::State::done) {
      throw conflict("run " + std::to_string(id) + " is ending; try again");
    }
    live->commands.push_back({[correct, answer](db::Store& store, Run& run) -> nlohmann::json {
                                auto corrected = correct(store);
                                run.explorer().replace_model(std::move(corrected.second));
                                return answer(store);
                              },
                              std::move(reply)});
  }
  live->cv.notify_all();
}

void RunManager::remove(std::int64_t id, const std::string& origin) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    reap_locked();
    Entry& e = registry_->at(id);
    if (live_.count(id)) throw conflict("run " + std::to_string(id) + " is live: stop it first");
    if (e.busy) throw conflict("run " + std::to_string(id) + " is busy with another command; try again");
    e.busy = true;
  }
  std::exception_ptr error;
  try {
    std::lock_guard<std::mutex> wlock(writer_mutex_);
    writer_->delete_run(id);
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (error) {
      registry_->at(id).busy = false;
    } else {
      registry_->erase(id);
    }
  }
  if (error) std::rethrow_exception(error);
  spdlog::info("run {} deleted by {}", id, command_origin(origin));
  hub_.broadcast({{"op", "deleted"}, {"run", id}});
}

}  // namespace affmap::server::live
