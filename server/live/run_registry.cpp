#include "server/live/run_registry.h"

#include <utility>
#include <vector>

#include "server/live/command_error.h"

namespace affmap::server::live {

void RunRegistry::load(db::Store& store) {
  for (db::RunInfo& info : store.list_runs()) {
    const db::RunId id = info.id;
    auto e = std::make_unique<RunEntry>(RunEntry::of_record(std::move(info)));
    if (e->info.iteration_count > 0) {
      for (const db::StoredMetric& m : store.metrics(id, e->info.iteration_count)) {
        e->metrics[m.metric.name] = m.metric.value;
      }
    }
    const auto events = store.events(id);
    if (!events.empty()) e->last_event = events.back().id;
    entries_[id] = std::move(e);
  }
  changed();
}

RunEntry* RunRegistry::find(std::int64_t id) const {
  auto it = entries_.find(id);
  return it == entries_.end() ? nullptr : it->second.get();
}

RunEntry& RunRegistry::at(std::int64_t id) const {
  RunEntry* e = find(id);
  if (!e) throw not_found("no run " + std::to_string(id));
  return *e;
}

void RunRegistry::add(std::int64_t id, std::unique_ptr<RunEntry> entry) {
  entries_[id] = std::move(entry);
  changed();
}

void RunRegistry::erase(std::int64_t id) {
  entries_.erase(id);
  changed();
}

void RunRegistry::for_each(const std::function<void(std::int64_t, const RunEntry&)>& f) const {
  for (const auto& [id, e] : entries_) f(id, *e);
}

std::vector<nlohmann::json> RunRegistry::summaries(
    const std::function<nlohmann::json(const RunEntry&)>& summarise) const {
  std::vector<nlohmann::json> out;
  out.reserve(entries_.size());
  for (auto it = entries_.rbegin(); it != entries_.rend(); ++it) out.push_back(summarise(*it->second));
  return out;
}

std::shared_ptr<const std::string> RunRegistry::listing(
    const std::function<nlohmann::json(const RunEntry&)>& summarise) const {
  if (!listing_) {
    nlohmann::json runs = nlohmann::json::array();
    for (nlohmann::json& s : summaries(summarise)) runs.push_back(std::move(s));
    listing_ = std::make_shared<const std::string>(nlohmann::json{{"runs", std::move(runs)}}.dump());
  }
  return listing_;
}

}  // namespace affmap::server::live
