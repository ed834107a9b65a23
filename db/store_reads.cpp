// Store: reading samples, metrics, events, corrections, scenes, states.

#include "db/internal/codec.h"
#include "db/internal/connection.h"
#include "db/internal/rows.h"
#include "db/store.h"

namespace affmap::db {
namespace {

using internal::Query;

constexpr char kSamples[] =
    "SELECT id, iteration, feature, label, label_source, primitive, target_x, target_y, "
    "target_z, normal_x, normal_y, normal_z, arm, segment_id, outcome_status, outcome_reason, "
    "outcome_arm, gripper_opening, duration, details, created_at FROM samples "
    "WHERE run_id = ?1 AND iteration >= ?2 ORDER BY iteration";
constexpr char kMetrics[] =
    "SELECT iteration, name, value FROM metrics WHERE run_id = ?1 AND iteration >= ?2 "
    "ORDER BY iteration, name";
constexpr char kEvents[] =
    "SELECT id, at, origin, kind, detail, iteration FROM events WHERE run_id = ?1 AND id > ?2 "
    "ORDER BY id";
constexpr char kLabels[] =
    "SELECT l.id, l.sample_id, s.iteration, l.old_label, l.new_label, l.old_source, l.who, "
    "l.reason, l.at, l.at_iteration FROM labels l JOIN samples s ON s.id = l.sample_id "
    "WHERE l.run_id = ?1 ORDER BY l.id";
constexpr char kScene[] =
    "SELECT frame_id, points, size FROM scenes WHERE run_id = ?1 AND iteration = ?2";
constexpr char kState[] =
    "SELECT state, state_size FROM iterations WHERE run_id = ?1 AND iteration = ?2";

/// Text the store wrote as an enum; a bad one means a damaged file.
template <typename Parse, typename Value>
auto parse_stored(Parse parse, const Value& text, const std::string& what) {
  try {
    return parse(text);
  } catch (const Error& e) {
    throw StoreError(StoreErrorKind::corrupt, what + ": " + e.what());
  }
}

core::Label stored_label(std::int64_t value, const std::string& what) {
  return parse_stored([](std::int64_t v) { return core::label_from_int(v); }, value, what);
}

StoredSample read_sample(const Query& q, RunId id) {
  StoredSample s;
  s.id = q.integer(0);
  s.iteration = q.integer(1);
  const std::string what = "sample " + std::to_string(s.id) + " of run " + std::to_string(id);
  SampleRecord& r = s.record;
  r.sample.feature = internal::decode_feature(q.blob(2), what);
  r.sample.label = stored_label(q.integer(3), what);
  r.sample.source = parse_stored(core::parse_label_source, q.text(4), what);
  r.sample.iteration = s.iteration;
  r.action.primitive = parse_stored(core::parse_primitive, q.text(5), what);
  for (int k = 0; k < 3; ++k) {
    r.action.target[k] = static_cast<float>(q.real(6 + k));
    r.action.normal[k] = static_cast<float>(q.real(9 + k));
  }
  r.action.arm = parse_stored(core::parse_arm, q.text(12), what);
  r.action.segment_id = static_cast<std::uint32_t>(q.integer(13));
  r.outcome.status = parse_stored(core::parse_outcome_status, q.text(14), what);
  r.outcome.reason = q.text(15);
  r.outcome.arm = parse_stored(core::parse_arm, q.text(16), what);
  r.outcome.gripper_opening = q.optional_real(17);
  r.outcome.duration = q.real(18);
  r.details = internal::parse_stored_json(q.text(19), what + " details");
  s.created_at = q.text(20);
  return s;
}

}  // namespace

std::vector<StoredSample> Store::samples(RunId id, std::int64_t from_iteration) {
  std::vector<StoredSample> out;
  Query q(*connection_, kSamples, "reading the samples of run " + std::to_string(id));
  q.bind(1, id).bind(2, from_iteration);
  while (q.step()) out.push_back(read_sample(q, id));
  return out;
}

std::vector<StoredMetric> Store::metrics(RunId id, std::int64_t from_iteration) {
  std::vector<StoredMetric> out;
  Query q(*connection_, kMetrics, "reading the metrics of run " + std::to_string(id));
  q.bind(1, id).bind(2, from_iteration);
  while (q.step()) out.push_back({q.integer(0), {q.text(1), q.optional_real(2)}});
  return out;
}

std::vector<StoredEvent> Store::events(RunId id, std::int64_t after_event_id) {
  std::vector<StoredEvent> out;
  Query q(*connection_, kEvents, "reading the events of run " + std::to_string(id));
  q.bind(1, id).bind(2, after_event_id);
  while (q.step()) {
    StoredEvent e;
    e.id = q.integer(0);
    e.at = q.text(1);
    e.event.origin = q.text(2);
    e.event.kind = q.text(3);
    e.event.detail = internal::parse_stored_json(q.text(4), "event " + std::to_string(e.id));
    if (!q.is_null(5)) e.event.iteration = q.integer(5);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<LabelCorrection> Store::label_history(RunId id) {
  std::vector<LabelCorrection> out;
  Query q(*connection_, kLabels, "reading the label corrections of run " + std::to_string(id));
  q.bind(1, id);
  while (q.step()) {
    LabelCorrection c;
    c.id = q.integer(0);
    c.sample_id = q.integer(1);
    c.sample_iteration = q.integer(2);
    const std::string what = "label correction " + std::to_string(c.id);
    c.old_label = stored_label(q.integer(3), what);
    c.new_label = stored_label(q.integer(4), what);
    c.old_source = parse_stored(core::parse_label_source, q.text(5), what);
    c.who = q.text(6);
    c.reason = q.text(7);
    c.at = q.text(8);
    c.at_iteration = q.integer(9);
    out.push_back(std::move(c));
  }
  return out;
}

std::optional<core::Cloud> Store::scene(RunId id, std::int64_t iteration) {
  Query q(*connection_, kScene, "reading the scene of iteration " + std::to_string(iteration));
  q.bind(1, id).bind(2, iteration);
  if (!q.step()) return std::nullopt;
  const std::string what = "scene of iteration " + std::to_string(iteration) + " of run " +
                           std::to_string(id);
  return internal::decode_points(
      internal::unpack(q.blob(1), static_cast<std::size_t>(q.integer(2)), what), q.text(0), what);
}

nlohmann::json Store::iteration_state(RunId id, std::int64_t iteration) {
  const std::string what = "iteration " + std::to_string(iteration) + " of run " + std::to_string(id);
  Query q(*connection_, kState, "reading the state of " + what);
  q.bind(1, id).bind(2, iteration);
  if (!q.step()) internal::throw_not_found("no " + what);
  return internal::parse_stored_json(
      internal::unpack(q.blob(0), static_cast<std::size_t>(q.integer(1)), what + " state"),
      what + " state");
}

}  // namespace affmap::db
