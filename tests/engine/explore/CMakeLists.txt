affmap_test(affmap_engine_explore_test
  SOURCES affordance_spec_test.cpp choice_test.cpp metrics_test.cpp explorer_test.cpp
    perception_pipeline_test.cpp effect_detectors_test.cpp experiment_config_test.cpp
  LINKS affmap_engine_explore LABELS engine)
