#include "server/live/records_json.h"

namespace affmap::server::live {

using nlohmann::json;

json sample_json(const db::StoredSample& s, const std::set<db::SampleId>& corrected) {
  const db::SampleRecord& r = s.record;
  const json& d = r.details;
  auto detail = [&](const char* key) { return d.is_object() && d.contains(key) ? d[key] : json(); };
  return {{"id", s.id},
          {"iteration", s.iteration},
          {"label", core::to_string(r.sample.label)},
          {"source", core::to_string(r.sample.source)},
          {"corrected", corrected.count(s.id) > 0},
          {"truth", detail("target_truth")},
          {"bootstrap", detail("bootstrap").is_boolean() ? detail("bootstrap") : json(false)},
          {"target", {r.action.target.x(), r.action.target.y(), r.action.target.z()}},
          {"normal", {r.action.normal.x(), r.action.normal.y(), r.action.normal.z()}},
          {"segment", r.action.segment_id},
          {"primitive", core::to_string(r.action.primitive)},
          {"arm", core::to_string(r.outcome.arm)},
          {"outcome", core::to_string(r.outcome.status)},
          {"created_at", s.created_at}};
}


json event_json(const db::StoredEvent& e) {
  return {{"id", e.id},
          {"at", e.at},
          {"origin", e.event.origin},
          {"kind", e.event.kind},
          {"iteration", e.event.iteration ? json(*e.event.iteration) : json()},
          {"detail", e.event.detail}};
}

}  // namespace affmap::server::live
