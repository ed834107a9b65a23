#include "server/run/run_export.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include "engine/core/error.h"
#include "server/run/sample_rows.h"

namespace affmap::server {
namespace {

using nlohmann::json;

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", value);  // double round trip
  return text;
}

}  // namespace

json stored_run_json(const db::RunInfo& r) {
  auto optional = [](const std::optional<std::string>& v) { return v ? json(*v) : json(); };
  return {{"id", r.id},
          {"name", r.name},
          {"status", db::to_string(r.status)},
          {"status_reason", r.status_reason},
          {"created_at", r.created_at},
          {"updated_at", r.updated_at},
          {"started_at", optional(r.started_at)},
          {"finished_at", optional(r.finished_at)},
          {"heartbeat_at", optional(r.heartbeat_at)},
          {"owner", optional(r.owner)},
          {"iterations", r.iteration_count},
          {"samples", r.sample_count},
          {"tags", r.tags},
          {"notes", r.notes},
          {"code_version", r.code_version},
          {"config", r.config}};
}

namespace {

/// The samples an operator relabelled.
std::set<db::SampleId> corrected_ids(const std::vector<db::LabelCorrection>& labels) {
  std::set<db::SampleId> out;
  for (const db::LabelCorrection& c : labels) out.insert(c.sample_id);
  return out;
}

/// The rows of samples.csv: every stored sample (its label the corrected one)
/// and every iteration that taught nothing, in iteration order.
std::vector<SampleRow> stored_rows(const std::vector<db::StoredSample>& samples,
                                   const std::vector<db::StoredEvent>& events,
                                   const std::vector<db::LabelCorrection>& labels) {
  const std::set<db::SampleId> corrected = corrected_ids(labels);
  std::vector<SampleRow> rows;
  for (const db::StoredSample& s : samples) rows.push_back(sample_row(s, corrected.count(s.id) > 0));
  for (const db::StoredEvent& e : events) {
    if (auto row = sample_row(e)) rows.push_back(std::move(*row));
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const SampleRow& a, const SampleRow& b) { return a.iteration < b.iteration; });
  return rows;
}

}  // namespace

std::vector<SampleRow> stored_sample_rows(db::Store& store, db::RunId id) {
  return stored_rows(store.samples(id), store.events(id), store.label_history(id));
}

namespace {

std::string samples_csv(const std::vector<SampleRow>& rows) {
  std::size_t dimension = 0;
  for (const SampleRow& r : rows) {
    if (r.sample) {
      dimension = static_cast<std::size_t>(r.sample->feature.size());
      break;
    }
  }
  std::string out = samples_csv_header(dimension);
  for (const SampleRow& r : rows) out += samples_csv_line(r, dimension);
  return out;
}

}  // namespace

json stored_event_json(const db::StoredEvent& e) {
  return {{"id", e.id},
          {"at", e.at},
          {"iteration", e.event.iteration ? json(*e.event.iteration) : json()},
          {"origin", e.event.origin},
          {"kind", e.event.kind},
          {"detail", e.event.detail}};
}

namespace {

json label_json(const db::LabelCorrection& c) {
  return {{"id", c.id},           {"sample_id", c.sample_id},
          {"sample_iteration", c.sample_iteration},
          {"old_label", core::to_int(c.old_label)},
          {"new_label", core::to_int(c.new_label)},
          {"old_source", core::to_string(c.old_source)},
          {"who", c.who},         {"reason", c.reason},
          {"at", c.at},           {"at_iteration", c.at_iteration}};
}

void write_file(const std::string& path, const std::string& text, std::vector<std::string>* written) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw Error(path + ": cannot open for writing");
  out << text;
  out.close();
  if (!out) throw Error(path + ": write failed (disk full?)");
  written->push_back(path);
}

std::string metrics_csv(const std::vector<db::StoredMetric>& metrics) {
  std::string out = "iteration,name,value\n";
  for (const auto& m : metrics) {
    out += std::to_string(m.iteration) + "," + csv_field(m.metric.name) + "," +
           (m.metric.value ? exact(*m.metric.value) : "") + "\n";
  }
  return out;
}

std::string events_csv(const std::vector<db::StoredEvent>& events) {
  std::string out = "id,at,iteration,origin,kind,detail\n";
  for (const auto& e : events) {
    out += std::to_string(e.id) + "," + e.at + "," +
           (e.event.iteration ? std::to_string(*e.event.iteration) : "") + "," +
           csv_field(e.event.origin) + "," + csv_field(e.event.kind) + "," + csv_field(e.event.detail.dump()) + "\n";
  }
  return out;
}

std::string labels_csv(const std::vector<db::LabelCorrection>& labels) {
  std::string out = "id,sample_id,sample_iteration,old_label,new_label,old_source,who,reason,at,at_iteration\n";
  for (const auto& c : labels) {
    out += std::to_string(c.id) + "," + std::to_string(c.sample_id) + "," +
           std::to_string(c.sample_iteration) + "," + std::to_string(core::to_int(c.old_label)) + "," +
           std::to_string(core::to_int(c.new_label)) + "," + std::string(core::to_string(c.old_source)) +
           "," + csv_field(c.who) + "," + csv_field(c.reason) + "," + c.at + "," +
           std::to_string(c.at_iteration) + "\n";
  }
  return out;
}

}  // namespace

ExportFormat parse_export_format(const std::string& text) {
  if (text == "csv") return ExportFormat::csv;
  if (text == "json") return ExportFormat::json;
  throw Error("unknown export format \"" + text + "\" (expected csv or json)");
}

json export_json(db::Store& store, db::RunId id) {
  const db::ResumeState state = store.load_resume(id);  // one consistent read of the run
  const json model = state.model ? state.model->to_json() : json();
  json all = {{"run", stored_run_json(state.run)}, {"model", model}};
  for (const char* key : {"samples", "metrics", "events", "labels"}) all[key] = json::array();
  const auto labels = store.label_history(id);
  const std::set<db::SampleId> corrected = corrected_ids(labels);
  for (const auto& s : store.samples(id)) {
    all["samples"].push_back(sample_json(sample_row(s, corrected.count(s.id) > 0), true));
  }
  for (const auto& m : store.metrics(id)) {
    all["metrics"].push_back({{"iteration", m.iteration}, {"name", m.metric.name},
                              {"value", m.metric.value ? json(*m.metric.value) : json()}});
  }
  for (const auto& e : store.events(id)) all["events"].push_back(stored_event_json(e));
  for (const auto& c : labels) all["labels"].push_back(label_json(c));
  return all;
}

std::string export_samples_csv(db::Store& store, db::RunId id) {
  store.run(id);  // not_found for an unknown run
  return samples_csv(stored_sample_rows(store, id));
}

std::vector<std::string> export_run(db::Store& store, db::RunId id, ExportFormat format,
                                    const std::string& out_dir) {
  const db::ResumeState state = store.load_resume(id);  // one consistent read of the run
  const auto samples = store.samples(id);
  const auto metrics = store.metrics(id);
  const auto events = store.events(id);
  const auto labels = store.label_history(id);
  const json model = state.model ? state.model->to_json() : json();
  std::error_code ec;
  const std::string base = out_dir + "/run-" + std::to_string(id);
  std::filesystem::create_directories(format == ExportFormat::csv ? base : out_dir, ec);
  if (ec) throw Error(out_dir + ": cannot create the folder (" + ec.message() + ")");
  std::vector<std::string> written;
  if (format == ExportFormat::json) {
    write_file(base + ".json", export_json(store, id).dump(1) + "\n", &written);
    return written;
  }
  write_file(base + "/run.json", stored_run_json(state.run).dump(1) + "\n", &written);
  write_file(base + "/samples.csv", samples_csv(stored_rows(samples, events, labels)), &written);
  write_file(base + "/metrics.csv", metrics_csv(metrics), &written);
  write_file(base + "/events.csv", events_csv(events), &written);
  write_file(base + "/labels.csv", labels_csv(labels), &written);
  if (state.model) write_file(base + "/model.json", model.dump(1) + "\n", &written);
  return written;
}

}  // namespace affmap::server
