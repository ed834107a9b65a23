// Store: what a run continues from, and label corrections (which rebuild
// the classifier).

#include "db/internal/connection.h"
#include "db/internal/process.h"
#include "db/internal/rows.h"
#include "db/internal/snapshots.h"
#include "db/store.h"

namespace affmap::db {
namespace {

using internal::Query;

constexpr char kSampleLabel[] =
    "SELECT iteration, label, label_source FROM samples WHERE id = ?1 AND run_id = ?2";
constexpr char kSetLabel[] =
    "UPDATE samples SET label = ?2, label_source = 'operator' WHERE id = ?1";
constexpr char kInsertLabel[] =
    "INSERT INTO labels (run_id, sample_id, old_label, new_label, old_source, who, reason, at, "
    "at_iteration) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)";

[[noreturn]] void corrupt(const std::string& what) {
  throw StoreError(StoreErrorKind::corrupt, what);
}

struct Correction {
  std::int64_t iteration = 0;
  std::int64_t old_label = 0;
};

/// Sets the sample's label (source operator) and records the correction.
Correction correct_label(internal::Connection& c, RunId id, SampleId sample, core::Label label,
                         const std::string& who, const std::string& reason, std::int64_t last,
                         const std::string& now) {
  const std::string what = "sample " + std::to_string(sample) + " of run " + std::to_string(id);
  Correction done;
  std::string old_source;
  {
    Query q(c, kSampleLabel, "reading " + what);
    q.bind(1, sample).bind(2, id);
    if (!q.step()) internal::throw_not_found("no " + what);
    done.iteration = q.integer(0);
    done.old_label = q.integer(1);
    old_source = q.text(2);
  }
  if (done.old_label == core::to_int(label)) {
    internal::throw_invalid(what + " already has label " + std::string(core::to_string(label)));
  }
  {
    Query q(c, kSetLabel, "relabelling " + what);
    q.bind(1, sample).bind(2, static_cast<std::int64_t>(core::to_int(label)));
    q.run();
  }
  Query q(c, kInsertLabel, "recording the correction of " + what);
  q.bind(1, id).bind(2, sample).bind(3, done.old_label);
  q.bind(4, static_cast<std::int64_t>(core::to_int(label))).bind(5, old_source);
  q.bind(6, who).bind(7, reason).bind(8, now).bind(9, last);
  q.run();
  return done;
}

}  // namespace

ResumeState Store::load_resume(RunId id) {
  internal::ReadTransaction read(*connection_, "loading run " + std::to_string(id));
  ResumeState r;
  r.run = internal::require_run(*connection_, id);
  r.next_iteration = r.run.iteration_count + 1;
  if (r.run.iteration_count == 0) return r;
  r.state = iteration_state(id, r.run.iteration_count);
  const std::string what = "run " + std::to_string(id);
  auto snapshot = internal::load_last_snapshot(*connection_, id);
  if (!snapshot) corrupt(what + " has iterations but no classifier snapshot");
  r.snapshot_iteration = snapshot->iteration;
  r.model.emplace(std::move(snapshot->model));
  for (const StoredSample& s : samples(id, snapshot->iteration + 1)) {
    try {
      r.model->add(s.record.sample.feature, s.record.sample.label);
    } catch (const Error& e) {
      corrupt(what + ": sample " + std::to_string(s.id) + " does not replay: " + e.what());
    }
    ++r.replayed_samples;
  }
  if (r.model->sample_count() != static_cast<std::size_t>(r.run.sample_count)) {
    corrupt(what + ": the snapshot and the samples since give " +
            std::to_string(r.model->sample_count()) + " samples, the run has " +
            std::to_string(r.run.sample_count));
  }
  return r;
}

engine::cmm::Model Store::relabel_sample(RunId id, SampleId sample, core::Label label,
                                         const std::string& who, const std::string& reason) {
  require_writer("relabel a sample");
  if (who.empty()) internal::throw_invalid("a label correction needs who made it");
  const std::string what = "sample " + std::to_string(sample) + " of run " + std::to_string(id);
  internal::Transaction tx(*connection_, "relabelling " + what);
  const RunInfo run = internal::require_run(*connection_, id);
  if (run.owner && *run.owner != internal::this_process_token() &&
      internal::process_alive(*run.owner)) {
    internal::throw_invalid("cannot relabel " + what + ": the run is " +
                            std::string(to_string(run.status)) + " in process " + *run.owner +
                            ", which holds its classifier: relabel through it");
  }
  const std::string now = internal::utc_now();
  const std::int64_t last = run.iteration_count;
  const Correction done = correct_label(*connection_, id, sample, label, who, reason, last, now);
  auto snapshot = internal::load_last_snapshot(*connection_, id);
  if (!snapshot) corrupt("run " + std::to_string(id) + " has samples but no classifier snapshot");
  std::vector<core::Sample> corrected;
  for (StoredSample& s : samples(id)) corrected.push_back(std::move(s.record.sample));
  engine::cmm::Model model = engine::cmm::Model::rebuild(
      snapshot->model.dimension(), snapshot->model.options(), corrected);
  internal::insert_snapshot(*connection_, id, last, "relabel", model, options_.compress_above, now);
  internal::insert_event(*connection_, id,
                         {who, "relabel",
                          {{"sample_id", sample},
                           {"sample_iteration", done.iteration},
                           {"old", core::to_string(core::label_from_int(done.old_label))},
                           {"new", core::to_string(label)},
                           {"reason", reason}},
                          last},
                         now);
  tx.commit();
  return model;
}

}  // namespace affmap::db
