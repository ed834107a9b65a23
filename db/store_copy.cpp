#include "db/store_copy.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "db/internal/connection.h"
#include "db/internal/migrations.h"
#include "db/store_error.h"
#include "engine/core/error.h"

namespace affmap::db {

namespace fs = std::filesystem;

void copy_store(const std::string& from, const std::string& to) {
  std::error_code ec;
  if (!fs::is_regular_file(from, ec)) {
    throw StoreError(StoreErrorKind::cannot_open, from + ": no store there to copy");
  }
  const std::string local = from + ".copy-" + std::to_string(getpid());
  fs::remove(local, ec);
  {
    internal::Connection c(from, internal::Connection::Mode::read_only);
    c.set_busy_timeout(10000);
    internal::check_schema(c, internal::migrations());
    internal::Query(c, "VACUUM INTO ?1", "copying " + from).bind(1, local).run();
  }
  const fs::path target(to);
  if (!target.parent_path().empty()) fs::create_directories(target.parent_path(), ec);
  const std::string partial = to + ".partial-" + std::to_string(getpid());
  fs::copy_file(local, partial, fs::copy_options::overwrite_existing, ec);
  std::error_code ignored;
  fs::remove(local, ignored);
  if (ec) {
    fs::remove(partial, ignored);
    throw Error(to + ": cannot write the store's copy there: " + ec.message());
  }
  fs::rename(partial, to, ec);
  if (ec) {
    fs::remove(partial, ignored);
    throw Error(to + ": cannot put the store's copy in place: " + ec.message());
  }
}

}  // namespace affmap::db
