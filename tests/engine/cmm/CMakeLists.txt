affmap_test(affmap_engine_cmm_test
  SOURCES
    options_test.cpp
    covariance_prior_test.cpp
    gaussian_test.cpp
    intersection_test.cpp
    split_test.cpp
    uncertainty_test.cpp
    model_test.cpp
    model_json_test.cpp
    model_prior_test.cpp
  LINKS affmap_engine_cmm LABELS engine)
