# Perception: clouds in/out, supervoxels, features, maps, effect detectors.
# PCL and OpenCV stay private: no public header of this folder includes them.
find_package(PCL 1.12 REQUIRED COMPONENTS common io octree kdtree search features segmentation filters)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

affmap_library(affmap_engine_perception FOLDER engine/perception
  SOURCES
    cloud_io.cpp
    workspace.cpp
    lab.cpp
    supervoxel_options.cpp
    supervoxels.cpp
    internal/organised_voxels.cpp
    internal/voxel_normals.cpp
    internal/vccs_seeds.cpp
    internal/vccs_flow.cpp
    internal/organised_supervoxels.cpp
    segmentation_quality.cpp
    features.cpp
    internal/lab_bins.cpp
    internal/local_fpfh.cpp
    internal/pair_bins.cpp
    relevance_map.cpp
    affordances_map.cpp
    display.cpp
    change_detector.cpp
    change_options.cpp
    screen_detector.cpp
    screen_options.cpp
    screen_locator.cpp
    gripper_detector.cpp
    reference_features.cpp
    internal/pcl_convert.cpp
    internal/file_check.cpp
  LINKS affmap_engine_core Eigen3::Eigen nlohmann_json::nlohmann_json)
target_include_directories(affmap_engine_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(affmap_engine_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(affmap_engine_perception PRIVATE
  pcl_common pcl_io pcl_octree pcl_kdtree pcl_search pcl_features pcl_segmentation pcl_filters
  ${OpenCV_LIBS})
# The pair-feature kernel must round as PCL's compiled code does: no fused
# multiply-add in any of its clones. No errno and no trap semantics (neither
# changes a value) let its branch-free loop vectorise.
set_source_files_properties(internal/pair_bins.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
# The organised supervoxels compute PCL's voxel normals, flow distances and
# centroids in PCL's float operations: no fused multiply-add there either,
# whatever flags a build adds.
set_source_files_properties(internal/voxel_normals.cpp internal/vccs_flow.cpp internal/organised_supervoxels.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
