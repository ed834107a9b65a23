#include "db/store_error.h"

namespace affmap::db {

std::string_view to_string(StoreErrorKind kind) {
  switch (kind) {
    case StoreErrorKind::full: return "full";
    case StoreErrorKind::read_only: return "read_only";
    case StoreErrorKind::locked: return "locked";
    case StoreErrorKind::not_a_database: return "not_a_database";
    case StoreErrorKind::future_schema: return "future_schema";
    case StoreErrorKind::corrupt: return "corrupt";
    case StoreErrorKind::cannot_open: return "cannot_open";
    case StoreErrorKind::io: return "io";
    case StoreErrorKind::not_found: return "not_found";
    case StoreErrorKind::invalid: return "invalid";
    case StoreErrorKind::other: return "other";
  }
  return "other";
}

}  // namespace affmap::db
