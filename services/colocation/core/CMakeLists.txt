# svr_colocation_core: the iterated error-state Kalman filter with the paper's drift term
# (penalty alternating minimization against the virtual map), voxel maps, de-skew, IMU
# initialisation, the VR matching error, the GICP/NDT map-alignment baseline (PCL, in
# map_alignment.cpp only), and what the node keeps between messages: its config, the pairing
# of virtual clouds with their poses and the run's counts. No DDS.
add_library(svr_colocation_core STATIC
  src/colocation.cpp
  src/colocation_config.cpp
  src/colocation_node_config.cpp
  src/colocation_parameters.cpp
  src/lis_filter.cpp
  src/map_alignment.cpp
  src/nav_state.cpp
  src/run_stats.cpp
  src/virtual_scan_pairer.cpp
  src/voxel_map.cpp
  src/vr_matching.cpp
)
add_library(svr::colocation_core ALIAS svr_colocation_core)
target_include_directories(svr_colocation_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_colocation_core PUBLIC svr_geometry svr_base Eigen3::Eigen)
target_compile_options(svr_colocation_core PRIVATE ${SVR_WARNING_FLAGS})
# Asking PCL's config for `registration` drags in VTK (and fails on its MPI target in this
# tree), so only the VTK-free components are found and the rest linked by name.
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search sample_consensus)
target_link_libraries(svr_colocation_core PRIVATE pcl_common pcl_kdtree pcl_search pcl_registration pcl_features
                                                  pcl_filters)
target_include_directories(svr_colocation_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# GCC 12 false positives inside Eigen's SSE loads as instantiated by PCL's registration headers.
set_source_files_properties(src/map_alignment.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
