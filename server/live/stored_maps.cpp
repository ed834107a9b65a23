#include "server/live/stored_maps.h"

#include <optional>
#include <utility>
#include <vector>

#include "db/store.h"
#include "server/live/run_manager_parts.h"
#include "server/live/rviz_maps.h"
#include "server/run/open_run.h"

namespace affmap::server::live {

std::shared_ptr<const MapSource> stored_run_maps(const std::string& db_path, std::int64_t run,
                                                 std::int64_t iterations) {
  auto store = db::Store::open_reader(db_path);
  std::optional<core::Cloud> cloud;
  std::int64_t at = iterations;
  for (; at >= 1 && at > iterations - 1000 && !cloud; --at) cloud = store->scene(run, at);
  if (!cloud) return nullptr;
  ++at;
  StoredRunOpening how;
  how.restore_robot = false;
  OpenedRun opened = open_stored_run(*store, run, how);
  if (opened.next_iteration() == 1) return nullptr;
  engine::explore::Explorer& explorer = opened.run().explorer();
  core::Observation observation;
  observation.cloud = std::move(*cloud);
  observation.cloud.labels.clear();
  explorer.observe(std::move(observation));
  const std::vector<ExtraLayer> layers = requirement_layers(
      opened.requirements(), explorer, required_colours(opened.stored_config(), opened.requirements()));
  return MapSource::capture(run, at, explorer, std::nullopt, layers);
}

}  // namespace affmap::server::live
