#pragma once
/// @file
/// Why the run manager refuses a command: the request names something wrong
/// (a field), something that is not there, or asks what the run's state
/// does not allow; or the server is stopping. The API answers each with its
/// HTTP status (server/api/api_error.h); the manager knows nothing of HTTP.

#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace affmap::server::live {

class CommandError : public Error {
 public:
  enum class Kind { invalid_field, not_found, conflict, unavailable };

  /// @param error a short kind as clients read it ("invalid field", "not found"...)
  /// @param detail a string or an object (e.g. {"field": ..., "message": ...})
  CommandError(Kind kind, std::string error, nlohmann::json detail)
      : Error(error + (detail.is_string() ? ": " + detail.get<std::string>()
                                           : detail.is_null() ? "" : ": " + detail.dump())),
        kind_(kind), error_(std::move(error)), detail_(std::move(detail)) {}

  Kind kind() const { return kind_; }
  const std::string& error() const { return error_; }
  const nlohmann::json& detail() const { return detail_; }

 private:
  Kind kind_;
  std::string error_;
  nlohmann::json detail_;
};

/// A field of the request (its path, e.g. "config.seed" or "tags[2]") is wrong.
inline CommandError invalid_field(const std::string& field, const std::string& message) {
  return CommandError(CommandError::Kind::invalid_field, "invalid field",
                      {{"field", field}, {"message", message}});
}
inline CommandError not_found(const std::string& what) {
  return CommandError(CommandError::Kind::not_found, "not found", what);
}
inline CommandError conflict(const std::string& why) {
  return CommandError(CommandError::Kind::conflict, "conflict", why);
}
/// The server is stopping and takes no new work.
inline CommandError shutting_down() {
  return CommandError(CommandError::Kind::unavailable, "shutting down", "the server is stopping");
}

}  // namespace affmap::server::live
