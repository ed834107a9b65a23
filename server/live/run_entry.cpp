#include "server/live/run_entry.h"

#include "db/run_status.h"

namespace affmap::server::live {

namespace {

nlohmann::json count_value(const std::map<std::string, std::optional<double>>& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end() || !it->second) return 0;
  return static_cast<std::int64_t>(*it->second);
}

}  // namespace

RunEntry RunEntry::of_record(db::RunInfo info) {
  RunEntry e;
  const nlohmann::json stored = std::move(info.config);
  info.config = nullptr;
  if (stored.is_object() && stored.contains("experiment")) {
    e.experiment = stored["experiment"];
    const nlohmann::json& a = e.experiment.value("affordance", nlohmann::json::object());
    e.affordance = a.value("name", "");
    e.primitive = a.value("primitive", "");
    e.detector = a.value("detector", "");
    e.iterations = e.experiment.value("iterations", 0);
    e.robot = stored.value("robot", "");
    e.affordances = affordance_layers(stored);
  }
  e.info = std::move(info);
  return e;
}

nlohmann::json run_summary(const RunEntry& e, const LiveStatus& live) {
  const db::RunInfo& info = e.info;
  auto opt = [](const std::optional<std::string>& s) { return s ? nlohmann::json(*s) : nlohmann::json(); };
  auto metric = [&](const char* key) {
    auto m = e.metrics.find(key);
    return m == e.metrics.end() ? nlohmann::json() : metric_value(m->second);
  };
  return {{"id", info.id},
          {"name", info.name},
          {"status", live.status.empty() ? std::string(db::to_string(info.status)) : live.status},
          {"pending", live.pending},
          {"awaiting", live.awaiting},
          {"status_reason", info.status_reason},
          {"live", live.live},
          {"resumable", !live.live && info.status != db::RunStatus::created && db::can_begin(info.status)},
          {"affordance", e.affordance},
          {"primitive", e.primitive},
          {"detector", e.detector},
          {"robot", e.robot},
          {"iteration", info.iteration_count},
          {"iterations", e.iterations},
          {"bootstrapping", e.bootstrapping},
          {"samples", {{"effect", count_value(e.metrics, "samples_effect")},
                       {"no_effect", count_value(e.metrics, "samples_no_effect")}}},
          {"components", {{"effect", count_value(e.metrics, "components_effect")},
                          {"no_effect", count_value(e.metrics, "components_no_effect")}}},
          {"quality", {{"precision", metric("precision")},
                       {"recall", metric("recall")},
                       {"balanced_accuracy", metric("balanced_accuracy")}}},
          {"tags", info.tags},
          {"notes", info.notes},
          {"created_at", info.created_at},
          {"updated_at", info.updated_at},
          {"started_at", opt(info.started_at)},
          {"finished_at", opt(info.finished_at)}};
}

nlohmann::json affordance_layers(const nlohmann::json& stored) {
  nlohmann::json out = nlohmann::json::array();
  if (!stored.is_object() || !stored.contains("experiment")) return out;
  const nlohmann::json a = stored["experiment"].value("affordance", nlohmann::json::object());
  const nlohmann::json colours = stored.value("required_colours", nlohmann::json::object());
  for (const auto& name : a.value("requires", nlohmann::json::array())) {
    if (!name.is_string()) continue;
    const std::string n = name.get<std::string>();
    out.push_back({{"name", n}, {"colour", colours.is_object() ? colours.value(n, "") : ""}});
  }
  out.push_back({{"name", a.value("name", "")}, {"colour", a.value("colour", "")}});
  return out;
}

}  // namespace affmap::server::live
