affmap_library(affmap_engine_cmm FOLDER engine/cmm
  SOURCES
    options.cpp
    covariance_prior.cpp
    gaussian.cpp
    component.cpp
    intersection.cpp
    split.cpp
    uncertainty.cpp
    model.cpp
    model_json.cpp
    internal/mahalanobis_kernel.cpp
  LINKS affmap_engine_core Eigen3::Eigen Boost::headers nlohmann_json::nlohmann_json)
