#pragma once
/// @file
/// Classifier snapshots: writing one, finding the newest.

#include <cstdint>
#include <optional>
#include <string>

#include "db/records.h"
#include "engine/cmm/model.h"

namespace affmap::db::internal {

class Connection;

/// Stores model.to_json() (packed) as the state after `iteration`.
/// @param reason "periodic" or "relabel"
void insert_snapshot(Connection& c, RunId id, std::int64_t iteration, const char* reason,
                     const engine::cmm::Model& model, std::int64_t compress_above,
                     const std::string& now);

/// Iteration of the run's newest snapshot (largest id), nullopt when none.
std::optional<std::int64_t> last_snapshot_iteration(Connection& c, RunId id);

/// The run's newest snapshot, decoded; nullopt when none.
/// @throw StoreError corrupt when it does not inflate or load (naming it)
struct Snapshot {
  std::int64_t id = 0;
  std::int64_t iteration = 0;
  std::size_t sample_count = 0;
  engine::cmm::Model model;
};
std::optional<Snapshot> load_last_snapshot(Connection& c, RunId id);

}  // namespace affmap::db::internal
