#pragma once
/// @file
/// An error the API answers with its HTTP status and the JSON body
/// {"error": "...", "detail": ...} (docs/api.md, "Errors").

#include <string>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "server/live/command_error.h"

namespace affmap::server::api {

class ApiError : public Error {
 public:
  /// @param status 4xx or 5xx
  /// @param error a short kind ("invalid field", "not found", "conflict"...)
  /// @param detail a string or an object (e.g. {"field": ..., "message": ...})
  ApiError(int status, std::string error, nlohmann::json detail = nullptr)
      : Error(error + (detail.is_string() ? ": " + detail.get<std::string>()
                                           : detail.is_null() ? "" : ": " + detail.dump())),
        status_(status), error_(std::move(error)), detail_(std::move(detail)) {}

  int status() const { return status_; }
  const std::string& error() const { return error_; }
  const nlohmann::json& detail() const { return detail_; }
  nlohmann::json body() const { return {{"error", error_}, {"detail", detail_}}; }

 private:
  int status_;
  std::string error_;
  nlohmann::json detail_;
};

/// 400 naming a field (its path in the body, e.g. "config.seed" or "tags[2]").
inline ApiError invalid_field(const std::string& field, const std::string& message) {
  return ApiError(400, "invalid field", {{"field", field}, {"message", message}});
}
inline ApiError not_found(const std::string& what) { return ApiError(404, "not found", what); }
inline ApiError conflict(const std::string& why) { return ApiError(409, "conflict", why); }

/// The answer to a command the run manager refused: 400, 404, 409 or 503.
inline ApiError api_error(const live::CommandError& e) {
  using Kind = live::CommandError::Kind;
  const int status = e.kind() == Kind::invalid_field ? 400
                     : e.kind() == Kind::not_found   ? 404
                     : e.kind() == Kind::conflict    ? 409
                                                     : 503;
  return ApiError(status, e.error(), e.detail());
}

}  // namespace affmap::server::api
