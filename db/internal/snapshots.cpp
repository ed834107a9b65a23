#include "db/internal/snapshots.h"

#include "db/internal/codec.h"
#include "db/internal/connection.h"
#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

constexpr char kInsertSnapshot[] =
    "INSERT INTO snapshots (run_id, iteration, reason, sample_count, state, size, created_at) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";
constexpr char kLastSnapshotIteration[] =
    "SELECT iteration FROM snapshots WHERE run_id = ?1 ORDER BY id DESC LIMIT 1";
constexpr char kLastSnapshot[] =
    "SELECT id, iteration, sample_count, state, size FROM snapshots WHERE run_id = ?1 "
    "ORDER BY id DESC LIMIT 1";

}  // namespace

void insert_snapshot(Connection& c, RunId id, std::int64_t iteration, const char* reason,
                     const engine::cmm::Model& model, std::int64_t compress_above,
                     const std::string& now) {
  const std::string state = model.to_json_string();
  Query q(c, kInsertSnapshot,
          "storing the classifier snapshot of iteration " + std::to_string(iteration) +
              " of run " + std::to_string(id));
  q.bind(1, id).bind(2, iteration).bind(3, reason);
  q.bind(4, static_cast<std::int64_t>(model.sample_count()));
  q.bind_blob(5, pack(state, static_cast<std::size_t>(compress_above)));
  q.bind(6, static_cast<std::int64_t>(state.size())).bind(7, now);
  q.run();
}

std::optional<std::int64_t> last_snapshot_iteration(Connection& c, RunId id) {
  Query q(c, kLastSnapshotIteration, "finding the last snapshot of run " + std::to_string(id));
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  return q.integer(0);
}

std::optional<Snapshot> load_last_snapshot(Connection& c, RunId id) {
  Query q(c, kLastSnapshot, "reading the last snapshot of run " + std::to_string(id));
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  const std::string what = "snapshot " + std::to_string(q.integer(0)) + " of run " +
                           std::to_string(id);
  const std::string state = unpack(q.blob(3), static_cast<std::size_t>(q.integer(4)), what);
  try {
    Snapshot s{q.integer(0), q.integer(1), static_cast<std::size_t>(q.integer(2)),
               engine::cmm::Model::from_json_string(state)};
    if (s.model.sample_count() != s.sample_count) {
      throw StoreError(StoreErrorKind::corrupt,
                       what + ": holds " + std::to_string(s.model.sample_count()) +
                           " samples, its row says " + std::to_string(s.sample_count));
    }
    return s;
  } catch (const StoreError&) {
    throw;
  } catch (const Error& e) {
    throw StoreError(StoreErrorKind::corrupt, what + " does not load: " + e.what());
  }
}

}  // namespace affmap::db::internal
