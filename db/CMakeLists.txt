# db/: the SQLite store. Depends on engine/core and engine/cmm only.
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)

# db/schema.sql is compiled in (the first migration runs it).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/schema.sql AFFMAP_SCHEMA_SQL)
configure_file(internal/schema_sql.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/schema_sql.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS schema.sql)

affmap_library(affmap_db FOLDER db
  SOURCES
    run_status.cpp
    store_options.cpp
    store.cpp
    store_runs.cpp
    store_iterations.cpp
    store_resume.cpp
    store_reads.cpp
    store_copy.cpp
    store_import.cpp
    store_error.cpp
    internal/connection.cpp
    internal/statement.cpp
    internal/migrations.cpp
    internal/codec.cpp
    internal/process.cpp
    internal/rows.cpp
    internal/snapshots.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/schema_sql.cpp
  LINKS affmap_engine_cmm affmap_engine_core SQLite::SQLite3 ZLIB::ZLIB nlohmann_json::nlohmann_json)
