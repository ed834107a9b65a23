#include "server/run/open_run.h"

#include "engine/core/error.h"
#include "server/run/store_listener.h"

namespace affmap::server {

OpenedRun::OpenedRun(OpenedRun&&) noexcept = default;
OpenedRun& OpenedRun::operator=(OpenedRun&&) noexcept = default;
OpenedRun::~OpenedRun() = default;

void OpenedRun::listen(db::Store* store, const std::vector<RunListener*>& listeners) {
  if (listening_) throw Error("the run's listeners are attached already");
  listening_ = true;
  if (store) {
    if (!id_) throw Error("a run kept in files only has no store to write to");
    durable_ = std::make_unique<StoreListener>(*store, *id_, run().robot());
    run().add_listener(durable_.get());
  }
  for (RunListener* listener : listeners) {
    if (listener) run().add_listener(listener);
  }
}

OpenedRun open_new_run(const engine::explore::ExperimentConfig& config, const RobotChoice& robot,
                       std::vector<engine::explore::Requirement> requirements, db::Store* store,
                       const NewRunRecord& record, const std::string& who) {
  OpenedRun opened;
  opened.config_ = config;
  opened.robot_ = robot;
  opened.requirements_ = requirements;
  opened.built_ = build_run(config, robot, std::move(requirements));
  if (store) {
    db::NewRun run;
    run.name = record.name;
    run.config = stored_run_config(config, robot, opened.requirements_);
    if (!record.files.empty()) run.config["files"] = record.files;
    run.tags = record.tags;
    run.notes = record.notes;
    run.code_version = record.code_version;
    opened.stored_config_ = run.config;
    opened.id_ = store->create_run(run, who);
    store->begin_run(*opened.id_, who);
  }
  return opened;
}

OpenedRun open_stored_run(db::Store& store, db::RunId id, const StoredRunOpening& how) {
  OpenedRun opened;
  const db::RunInfo info = store.run(id);
  StoredRunConfig stored = parse_stored_run_config(info.config, id);
  if (how.iterations > 0) stored.config.iterations = how.iterations;
  opened.config_ = stored.config;
  opened.robot_ = stored.robot;
  opened.requirements_ = stored.requirements;
  opened.stored_config_ = info.config;
  opened.id_ = id;
  // Built before the run is taken: a run that cannot be rebuilt stays as
  // it was in the store.
  opened.built_ = build_run(stored.config, stored.robot, std::move(stored.requirements));
  const db::ResumeState resume = how.begin_as ? store.begin_run(id, *how.begin_as) : store.load_resume(id);
  if (resume.model) {
    nlohmann::json explorer = resume.state.at("explorer");
    explorer["model"] = resume.model->to_json();
    opened.run().explorer().restore(explorer);
    if (how.restore_robot) opened.run().robot().restore_state(resume.state.at("robot"));
  }
  opened.next_iteration_ = resume.next_iteration;
  return opened;
}

}  // namespace affmap::server
