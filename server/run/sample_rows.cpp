#include "server/run/sample_rows.h"

#include "engine/core/error.h"
#include "engine/core/label.h"
#include "engine/core/options_json.h"

namespace affmap::server {
namespace {

using nlohmann::json;

json vector_json(const Eigen::Vector3f& v) {
  return {core::as_written(v.x()), core::as_written(v.y()), core::as_written(v.z())};
}

Eigen::Vector3f vector_of(const json& j, const Eigen::Vector3f& fallback) {
  if (!j.is_array() || j.size() != 3) return fallback;
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) return fallback;
    v[k] = j[k].get<float>();
  }
  return v;
}

/// The keys a row keeps beside its sample (or in its not_learnt event).
void add_row_keys(json& out, const IterationReport& report) {
  const engine::explore::Interaction& i = report.interaction;
  out["bootstrap"] = i.bootstrap;
  out["target_truth"] = report.target_truth ? json(*report.target_truth) : json();
  out["choice_probability"] = i.choice_probability;
  out["unreachable_before"] = report.unreachable_before;
  out["target_object"] = report.target_object;
  if (i.outcome.shortfall) out["shortfall"] = *i.outcome.shortfall;
}

void read_row_keys(const json& d, SampleRow& row) {
  if (!d.is_object()) return;
  if (d.contains("bootstrap") && d["bootstrap"].is_boolean()) row.bootstrap = d["bootstrap"].get<bool>();
  if (d.contains("target_truth") && d["target_truth"].is_boolean()) row.truth = d["target_truth"].get<bool>();
  if (d.contains("choice_probability") && d["choice_probability"].is_number()) {
    row.choice_probability = d["choice_probability"].get<double>();
  }
  if (d.contains("unreachable_before") && d["unreachable_before"].is_number_integer()) {
    row.unreachable_before = d["unreachable_before"].get<int>();
  }
  if (d.contains("target_object") && d["target_object"].is_string()) {
    row.target_object = d["target_object"].get<std::string>();
  }
  if (d.contains("shortfall") && d["shortfall"].is_number()) row.outcome.shortfall = d["shortfall"].get<double>();
}

template <typename T>
std::string optional_text(const std::optional<T>& v) {
  if (!v) return "";
  if constexpr (std::is_same_v<T, bool>) return *v ? "1" : "0";
  if constexpr (std::is_same_v<T, int>) return std::to_string(*v);
  if constexpr (std::is_same_v<T, double>) return core::exact_text(*v);
  return "";
}

}  // namespace

SampleRow sample_row(const IterationReport& report) {
  const engine::explore::Interaction& i = report.interaction;
  SampleRow row;
  row.iteration = i.iteration;
  row.action = i.action;
  row.outcome = i.outcome;
  row.sample = i.sample;
  row.bootstrap = i.bootstrap;
  row.truth = report.target_truth;
  row.choice_probability = i.choice_probability;
  row.unreachable_before = report.unreachable_before;
  row.target_object = report.target_object;
  return row;
}

nlohmann::json stored_details(const IterationReport& report) {
  const engine::explore::Interaction& i = report.interaction;
  json out = json::object();
  if (!i.sample) {
    // The event's own words first, for the event log.
    out["outcome"] = std::string(core::to_string(i.outcome.status));
    out["reason"] = i.outcome.reason;
    out["segment"] = i.action.segment_id;
    out["primitive"] = std::string(core::to_string(i.action.primitive));
    out["arm"] = std::string(core::to_string(i.action.arm));
    out["target"] = vector_json(i.action.target);
    out["normal"] = vector_json(i.action.normal);
    out["outcome_arm"] = std::string(core::to_string(i.outcome.arm));
    out["gripper_opening"] = i.outcome.gripper_opening ? json(*i.outcome.gripper_opening) : json();
    out["duration"] = i.outcome.duration;
  }
  add_row_keys(out, report);
  return out;
}

SampleRow sample_row(const db::StoredSample& stored, bool corrected) {
  const db::SampleRecord& r = stored.record;
  SampleRow row;
  row.iteration = stored.iteration;
  row.action = r.action;
  row.outcome = r.outcome;
  row.sample = r.sample;
  row.sample->iteration = stored.iteration;
  row.corrected = corrected;
  row.id = stored.id;
  row.created_at = stored.created_at;
  read_row_keys(r.details, row);
  return row;
}

std::optional<SampleRow> sample_row(const db::StoredEvent& event) {
  const db::Event& e = event.event;
  if (e.kind != "not_learnt" || !e.iteration || !e.detail.is_object()) return std::nullopt;
  const json& d = e.detail;
  SampleRow row;
  row.iteration = *e.iteration;
  row.created_at = event.at;
  const auto text = [&](const char* key) { return d.contains(key) && d[key].is_string() ? d[key].get<std::string>() : ""; };
  try {
    if (!text("outcome").empty()) row.outcome.status = core::parse_outcome_status(text("outcome"));
    if (!text("primitive").empty()) row.action.primitive = core::parse_primitive(text("primitive"));
    if (!text("arm").empty()) row.action.arm = core::parse_arm(text("arm"));
    if (!text("outcome_arm").empty()) row.outcome.arm = core::parse_arm(text("outcome_arm"));
  } catch (const Error&) {
    // A value this build does not know: the row keeps the defaults.
  }
  row.outcome.reason = text("reason");
  if (d.contains("segment") && d["segment"].is_number_integer() && d["segment"].get<long long>() >= 0) {
    row.action.segment_id = d["segment"].get<std::uint32_t>();
  }
  row.action.target = vector_of(d.value("target", json()), row.action.target);
  row.action.normal = vector_of(d.value("normal", json()), row.action.normal);
  if (d.contains("gripper_opening") && d["gripper_opening"].is_number()) {
    row.outcome.gripper_opening = d["gripper_opening"].get<double>();
  }
  if (d.contains("duration") && d["duration"].is_number()) row.outcome.duration = d["duration"].get<double>();
  read_row_keys(d, row);
  return row;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string samples_csv_header(std::size_t dimension) {
  std::string out =
      "iteration,label,source,corrected,bootstrap,truth,choice_probability,unreachable_before,target_object,"
      "segment,primitive,arm,target_x,target_y,target_z,normal_x,normal_y,normal_z,outcome,reason,outcome_arm,"
      "gripper_opening,shortfall,duration";
  for (std::size_t d = 0; d < dimension; ++d) out += ",f" + std::to_string(d);
  return out + "\n";
}

std::string samples_csv_line(const SampleRow& row, std::size_t dimension) {
  const core::Action& a = row.action;
  const core::Outcome& o = row.outcome;
  std::string out = std::to_string(row.iteration);
  const auto add = [&out](const std::string& cell) {
    out += ',';
    out += cell;
  };
  add(row.sample ? std::to_string(core::to_int(row.sample->label)) : "");
  add(row.sample ? std::string(core::to_string(row.sample->source)) : "");
  add(row.corrected ? "1" : "0");
  add(row.bootstrap ? "1" : "0");
  add(optional_text(row.truth));
  add(optional_text(row.choice_probability));
  add(optional_text(row.unreachable_before));
  add(csv_field(row.target_object));
  add(std::to_string(a.segment_id));
  add(std::string(core::to_string(a.primitive)));
  add(std::string(core::to_string(a.arm)));
  for (int k = 0; k < 3; ++k) add(core::exact_text(a.target[k]));
  for (int k = 0; k < 3; ++k) add(core::exact_text(a.normal[k]));
  add(std::string(core::to_string(o.status)));
  add(csv_field(o.reason));
  add(std::string(core::to_string(o.arm)));
  add(optional_text(o.gripper_opening));
  add(optional_text(o.shortfall));
  add(core::exact_text(o.duration));
  for (std::size_t d = 0; d < dimension; ++d) {
    const bool has = row.sample && static_cast<std::size_t>(row.sample->feature.size()) > d;
    add(has ? core::exact_text(row.sample->feature[static_cast<Eigen::Index>(d)]) : "");
  }
  return out + "\n";
}

nlohmann::json sample_json(const SampleRow& row, bool with_feature) {
  const core::Action& a = row.action;
  const core::Outcome& o = row.outcome;
  json out = {{"iteration", row.iteration},
              {"label", row.sample ? json(std::string(core::to_string(row.sample->label))) : json()},
              {"source", row.sample ? json(std::string(core::to_string(row.sample->source))) : json()},
              {"corrected", row.corrected},
              {"bootstrap", row.bootstrap},
              {"truth", row.truth ? json(*row.truth) : json()},
              {"choice_probability", row.choice_probability ? json(*row.choice_probability) : json()},
              {"unreachable_before", row.unreachable_before ? json(*row.unreachable_before) : json()},
              {"target_object", row.target_object},
              {"segment", a.segment_id},
              {"primitive", std::string(core::to_string(a.primitive))},
              {"arm", std::string(core::to_string(a.arm))},
              {"target", vector_json(a.target)},
              {"normal", vector_json(a.normal)},
              {"outcome", std::string(core::to_string(o.status))},
              {"reason", o.reason},
              {"outcome_arm", std::string(core::to_string(o.arm))},
              {"gripper_opening", o.gripper_opening ? json(*o.gripper_opening) : json()},
              {"shortfall", o.shortfall ? json(*o.shortfall) : json()},
              {"duration", o.duration}};
  if (row.id) out["id"] = *row.id;
  if (!row.created_at.empty()) out["created_at"] = row.created_at;
  if (with_feature) {
    json feature = json::array();
    if (row.sample) {
      for (Eigen::Index d = 0; d < row.sample->feature.size(); ++d) {
        feature.push_back(core::as_written(row.sample->feature[d]));
      }
    }
    out["feature"] = std::move(feature);
  }
  return out;
}

}  // namespace affmap::server
