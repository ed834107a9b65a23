affmap_test(affmap_engine_core_test
  SOURCES label_test.cpp feature_test.cpp rng_test.cpp options_json_test.cpp
  LINKS affmap_engine_core LABELS engine)
