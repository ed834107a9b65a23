#pragma once
/// @file
/// The runs a server knows, by id: one RunEntry each, loaded from the store
/// when the server starts and kept up to date by the run manager, and the
/// serialised listing of GET /api/runs, kept until a run changes.
/// Not thread-safe: the run manager guards it with its mutex.
/// Not for use outside server/live.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "db/store.h"
#include "server/live/run_entry.h"

namespace affmap::server::live {

class RunRegistry {
 public:
  /// Every run of the store, with its last iteration's metrics and its last
  /// event's id (the events after it are the ones still to publish).
  void load(db::Store& store);

  /// nullptr when there is no run `id` (never was, or deleted).
  RunEntry* find(std::int64_t id) const;
  /// @throw CommandError 404 "no run ID"
  RunEntry& at(std::int64_t id) const;
  void add(std::int64_t id, std::unique_ptr<RunEntry> entry);
  void erase(std::int64_t id);
  std::size_t size() const { return entries_.size(); }
  /// Calls `f(id, entry)` for every run, oldest first.
  void for_each(const std::function<void(std::int64_t, const RunEntry&)>& f) const;

  /// Every run's summary, newest first.
  std::vector<nlohmann::json> summaries(const std::function<nlohmann::json(const RunEntry&)>& summarise) const;
  /// {"runs": summaries(...)} serialised, shared until changed() says a run's
  /// summary may differ.
  std::shared_ptr<const std::string> listing(const std::function<nlohmann::json(const RunEntry&)>& summarise) const;
  /// Drops the kept listing: a run was added, removed, or its summary changed.
  void changed() { listing_.reset(); }

 private:
  std::map<std::int64_t, std::unique_ptr<RunEntry>> entries_;
  mutable std::shared_ptr<const std::string> listing_;
};

}  // namespace affmap::server::live
