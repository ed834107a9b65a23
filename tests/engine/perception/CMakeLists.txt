affmap_test(affmap_engine_perception_test
  SOURCES
    lab_test.cpp
    workspace_test.cpp
    cloud_io_test.cpp
    supervoxels_test.cpp
    features_test.cpp
    pair_bins_test.cpp
    change_detector_test.cpp
    maps_test.cpp
    detectors_test.cpp
    screen_locator_test.cpp
  LINKS affmap_engine_perception LABELS engine perception)
