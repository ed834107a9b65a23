#include "server/live/records_json.h"

#include "server/run/run_export.h"
#include "server/run/sample_rows.h"

namespace affmap::server::live {

using nlohmann::json;

json sample_json(const db::StoredSample& s, const std::set<db::SampleId>& corrected) {
  return server::sample_json(sample_row(s, corrected.count(s.id) > 0), false);
}


json event_json(const db::StoredEvent& e) { return stored_event_json(e); }

}  // namespace affmap::server::live
