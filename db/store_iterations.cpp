// Store::append_iteration: one iteration, one transaction.

#include <cmath>
#include <set>

#include "db/internal/codec.h"
#include "db/internal/connection.h"
#include "db/internal/process.h"
#include "db/internal/rows.h"
#include "db/internal/snapshots.h"
#include "db/store.h"

namespace affmap::db {
namespace {

using internal::Connection;
using internal::Query;

constexpr char kInsertIteration[] =
    "INSERT INTO iterations (run_id, iteration, committed_at, state, state_size) "
    "VALUES (?1, ?2, ?3, ?4, ?5)";
constexpr char kInsertSample[] =
    "INSERT INTO samples (run_id, iteration, feature, dimension, label, label_source, primitive, "
    "target_x, target_y, target_z, normal_x, normal_y, normal_z, arm, segment_id, "
    "outcome_status, outcome_reason, outcome_arm, gripper_opening, duration, details, created_at) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
    "?19, ?20, ?21, ?22)";
constexpr char kInsertMetric[] =
    "INSERT INTO metrics (run_id, iteration, name, value) VALUES (?1, ?2, ?3, ?4)";
constexpr char kInsertScene[] =
    "INSERT INTO scenes (run_id, iteration, frame_id, point_stride, point_count, points, size) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";
constexpr char kStoredLabels[] = "SELECT label FROM samples WHERE run_id = ?1 ORDER BY iteration";
constexpr char kTouchRun[] = "UPDATE runs SET heartbeat_at = ?2, updated_at = ?2 WHERE id = ?1";

std::string at(RunId id, std::int64_t iteration) {
  return "iteration " + std::to_string(iteration) + " of run " + std::to_string(id);
}

void validate_record(const IterationRecord& r, const engine::cmm::Model& model, const std::string& where) {
  if (!r.state.is_object() && !r.state.is_null()) {
    internal::throw_invalid(where + ": state must be a JSON object");
  }
  std::set<std::string> names;
  for (const Metric& m : r.metrics) {
    if (m.name.empty()) internal::throw_invalid(where + ": a metric has an empty name");
    if (!names.insert(m.name).second) {
      internal::throw_invalid(where + ": metric \"" + m.name + "\" given twice");
    }
    if (m.value && !std::isfinite(*m.value)) {
      internal::throw_invalid(where + ": metric \"" + m.name +
                              "\" is not finite (give no value for an undefined metric)");
    }
  }
  if (!r.sample) return;
  try {
    core::validate_feature(r.sample->sample.feature, model.dimension(), where + " sample");
  } catch (const Error& e) {
    internal::throw_invalid(e.what());
  }
  const nlohmann::json& details = r.sample->details;
  if (!details.is_object() && !details.is_null()) {
    internal::throw_invalid(where + ": sample details must be a JSON object");
  }
}

/// The model must be the stored samples plus this one, learned in order:
/// otherwise a resume would not rebuild it.
void check_model(Connection& c, RunId id, const IterationRecord& r,
                 const engine::cmm::Model& model, const std::string& where) {
  std::size_t n = 0;
  const auto& labels = model.labels();
  Query q(c, kStoredLabels, "reading the labels of run " + std::to_string(id));
  q.bind(1, id);
  while (q.step()) {
    if (n >= labels.size() || core::to_int(labels[n]) != q.integer(0)) {
      internal::throw_invalid(where + ": the model does not match the stored samples (sample " +
                              std::to_string(n) + " differs or is missing; was a relabel not "
                              "applied to the run's model?)");
    }
    ++n;
  }
  const std::size_t expected = n + (r.sample ? 1 : 0);
  if (model.sample_count() != expected) {
    internal::throw_invalid(where + ": the model holds " + std::to_string(model.sample_count()) +
                            " samples, the store " + std::to_string(n) + " plus this iteration's " +
                            std::to_string(expected - n) + ": learn exactly the appended sample");
  }
  if (r.sample && (model.labels().back() != r.sample->sample.label ||
                   internal::encode_feature(model.features().back()) !=
                       internal::encode_feature(r.sample->sample.feature))) {
    internal::throw_invalid(where + ": the model's last sample is not this iteration's sample");
  }
}

void insert_sample(Connection& c, RunId id, std::int64_t iteration, const SampleRecord& s,
                   const std::string& now) {
  Query q(c, kInsertSample, "storing the sample of " + at(id, iteration));
  q.bind(1, id).bind(2, iteration);
  q.bind_blob(3, internal::encode_feature(s.sample.feature));
  q.bind(4, static_cast<std::int64_t>(s.sample.feature.size()));
  q.bind(5, static_cast<std::int64_t>(core::to_int(s.sample.label)));
  q.bind(6, core::to_string(s.sample.source)).bind(7, core::to_string(s.action.primitive));
  for (int k = 0; k < 3; ++k) {
    q.bind(8 + k, static_cast<double>(s.action.target[k]));
    q.bind(11 + k, static_cast<double>(s.action.normal[k]));
  }
  q.bind(14, core::to_string(s.action.arm)).bind(15, static_cast<std::int64_t>(s.action.segment_id));
  q.bind(16, core::to_string(s.outcome.status)).bind(17, s.outcome.reason);
  q.bind(18, core::to_string(s.outcome.arm)).bind(19, s.outcome.gripper_opening);
  const nlohmann::json details = s.details.is_null() ? nlohmann::json::object() : s.details;
  q.bind(20, s.outcome.duration).bind(21, internal::dump_json(details, "sample details"));
  q.bind(22, now);
  q.run();
}

void insert_iteration_row(Connection& c, RunId id, const IterationRecord& r, const std::string& now,
                          std::size_t compress_above) {
  const std::string where = at(id, r.iteration);
  const std::string state =
      internal::dump_json(r.state.is_null() ? nlohmann::json::object() : r.state, where + " state");
  Query q(c, kInsertIteration, "storing " + where);
  q.bind(1, id).bind(2, r.iteration).bind(3, now);
  q.bind_blob(4, internal::pack(state, compress_above));
  q.bind(5, static_cast<std::int64_t>(state.size()));
  q.run();
}

void insert_metrics_and_events(Connection& c, RunId id, const IterationRecord& r,
                               const std::string& now) {
  for (const Metric& m : r.metrics) {
    Query q(c, kInsertMetric, "storing metric \"" + m.name + "\" of " + at(id, r.iteration));
    q.bind(1, id).bind(2, r.iteration).bind(3, m.name).bind(4, m.value);
    q.run();
  }
  for (Event e : r.events) {
    e.iteration = r.iteration;
    internal::insert_event(c, id, e, now);
  }
}

void insert_scene(Connection& c, RunId id, std::int64_t iteration, const core::Cloud& scene,
                  std::size_t stride, std::size_t compress_above) {
  const std::string points = internal::encode_points(scene, stride);
  Query q(c, kInsertScene, "storing the scene of " + at(id, iteration));
  q.bind(1, id).bind(2, iteration).bind(3, scene.frame_id);
  q.bind(4, static_cast<std::int64_t>(stride));
  q.bind(5, static_cast<std::int64_t>(points.size() / 15));
  q.bind_blob(6, internal::pack(points, compress_above));
  q.bind(7, static_cast<std::int64_t>(points.size()));
  q.run();
}

}  // namespace

IterationAck Store::append_iteration(RunId id, const IterationRecord& r,
                                     const engine::cmm::Model& model) {
  require_writer("append an iteration");
  const std::string where = at(id, r.iteration);
  validate_record(r, model, where);
  internal::Transaction tx(*connection_, "appending " + where);
  const RunInfo run = internal::require_run(*connection_, id);
  if (run.status != RunStatus::running) {
    internal::throw_invalid(where + ": the run is " + std::string(to_string(run.status)) +
                            ", not running");
  }
  require_owner(run, "append an iteration to");
  if (r.iteration != run.iteration_count + 1) {
    internal::throw_invalid(where + ": the store expects iteration " +
                            std::to_string(run.iteration_count + 1) + " next");
  }
  check_model(*connection_, id, r, model, where);

  IterationAck ack{r.iteration, false, false, internal::utc_now()};
  const std::string& now = ack.committed_at;
  const auto compress_above = static_cast<std::size_t>(options_.compress_above);
  insert_iteration_row(*connection_, id, r, now, compress_above);
  if (r.sample) insert_sample(*connection_, id, r.iteration, *r.sample, now);
  insert_metrics_and_events(*connection_, id, r, now);
  if (r.scene && options_.scene_every > 0 && (r.iteration - 1) % options_.scene_every == 0) {
    insert_scene(*connection_, id, r.iteration, *r.scene,
                 static_cast<std::size_t>(options_.scene_point_stride), compress_above);
    ack.scene_written = true;
  }
  const auto last_snapshot = internal::last_snapshot_iteration(*connection_, id);
  if (!last_snapshot || r.iteration - *last_snapshot >= options_.snapshot_every) {
    internal::insert_snapshot(*connection_, id, r.iteration, "periodic", model,
                              options_.compress_above, now);
    ack.snapshot_written = true;
  }
  {
    Query touch(*connection_, kTouchRun, "recording the heartbeat of run " + std::to_string(id));
    touch.bind(1, id).bind(2, now);
    touch.run();
  }
  tx.commit();  // durable from here: the caller may acknowledge the iteration
  return ack;
}

}  // namespace affmap::db
