#include "db/internal/snapshots.h"

#include "db/internal/codec.h"

#include <cstring>

#include <nlohmann/json.hpp>
#include "db/internal/connection.h"
#include "db/store_error.h"

namespace affmap::db::internal {
namespace {

constexpr char kInsertSnapshot[] =
    "INSERT INTO snapshots (run_id, iteration, reason, sample_count, state, size, created_at) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)";
constexpr char kLastSnapshotIteration[] =
    "SELECT iteration FROM snapshots WHERE run_id = ?1 ORDER BY id DESC LIMIT 1";
constexpr char kFeatures[] =
    "SELECT feature FROM samples WHERE run_id = ?1 AND iteration <= ?2 ORDER BY iteration";
constexpr char kLastSnapshot[] =
    "SELECT id, iteration, sample_count, state, size FROM snapshots WHERE run_id = ?1 "
    "ORDER BY id DESC LIMIT 1";

/// The features of the run's samples up to `iteration`, in learning order.
std::vector<Bytes> stored_features(Connection& c, RunId id, std::int64_t iteration) {
  std::vector<Bytes> out;
  Query q(c, kFeatures, "reading the features of run " + std::to_string(id));
  q.bind(1, id).bind(2, iteration);
  while (q.step()) out.push_back(q.blob(0));
  return out;
}

/// Bit for bit, without building a blob.
bool same_feature(const core::Feature& feature, const Bytes& blob) {
  if (blob.size() != static_cast<std::size_t>(feature.size()) * 4) return false;
  for (Eigen::Index d = 0; d < feature.size(); ++d) {
    std::uint32_t bits;
    std::memcpy(&bits, &feature[d], 4);
    const std::uint8_t* b = &blob[static_cast<std::size_t>(d) * 4];
    const std::uint32_t stored = static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
                                 static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
    if (bits != stored) return false;
  }
  return true;
}

}  // namespace

void insert_snapshot(Connection& c, RunId id, std::int64_t iteration, const char* reason,
                     const engine::cmm::Model& model, std::int64_t compress_above,
                     const std::string& now) {
  // The features are stored once, exactly, in samples.feature; the snapshot
  // leaves them out (most of its size and time) once they are checked equal.
  const std::vector<Bytes> stored = stored_features(c, id, iteration);
  const auto& features = model.features();
  bool same = stored.size() == features.size();
  for (std::size_t i = 0; same && i < stored.size(); ++i) same = same_feature(features[i], stored[i]);
  if (!same) {
    throw StoreError(StoreErrorKind::invalid,
                     "run " + std::to_string(id) + " iteration " + std::to_string(iteration) +
                         ": the model's samples are not the run's stored samples in order (" +
                         std::to_string(features.size()) + " in the model, " +
                         std::to_string(stored.size()) + " stored)");
  }
  nlohmann::json json = model.to_json();
  json.erase("features");
  const std::string state = json.dump();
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
  const std::int64_t snapshot_id = q.integer(0), iteration = q.integer(1);
  const auto sample_count = static_cast<std::size_t>(q.integer(2));
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(unpack(q.blob(3), static_cast<std::size_t>(q.integer(4)), what));
  } catch (const nlohmann::json::exception& e) {
    throw StoreError(StoreErrorKind::corrupt, what + " is not valid JSON (" + e.what() + ")");
  }
  nlohmann::json features = nlohmann::json::array();
  for (const Bytes& blob : stored_features(c, id, iteration)) {
    const core::Feature f = decode_feature(blob, what + " sample");
    nlohmann::json values = nlohmann::json::array();
    for (Eigen::Index d = 0; d < f.size(); ++d) values.push_back(static_cast<double>(f[d]));
    features.push_back(std::move(values));
  }
  json["features"] = std::move(features);
  try {
    Snapshot s{snapshot_id, iteration, sample_count, engine::cmm::Model::from_json(json)};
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
