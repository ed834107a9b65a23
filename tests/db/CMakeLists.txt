# Tests of the SQLite store (db/).
find_package(SQLite3 REQUIRED)

affmap_test(affmap_db_test
  SOURCES
    run_status_test.cpp
    store_options_test.cpp
    codec_test.cpp
    migrations_test.cpp
    store_test.cpp
    store_iteration_test.cpp
    store_resume_test.cpp
    store_faults_test.cpp
    store_concurrency_test.cpp
  LINKS affmap_db SQLite::SQLite3 Threads::Threads
  LABELS db)
