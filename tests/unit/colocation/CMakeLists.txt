# The colocation core without DDS: IMU propagation and its Jacobians, voxel maps and plane
# fits, the drift solver and the PAM update, the pipeline's robustness, the filter on the
# simulated robot in both worlds, the node's config and what the node keeps between messages.
svr_add_test(colocation_nav_state_test SOURCES nav_state_test.cpp LIBS svr_colocation_core)
svr_add_test(colocation_voxel_map_test SOURCES voxel_map_test.cpp LIBS svr_colocation_core)
svr_add_test(colocation_lis_filter_test SOURCES lis_filter_test.cpp LIBS svr_colocation_core)
svr_add_test(colocation_pipeline_test SOURCES colocation_test.cpp LIBS svr_colocation_core GTest::gmock)
svr_add_test(colocation_vr_matching_test SOURCES vr_matching_test.cpp LIBS svr_colocation_core GTest::gmock)
svr_add_test(colocation_map_alignment_test SOURCES map_alignment_test.cpp LIBS svr_colocation_core GTest::gmock)
svr_add_test(colocation_config_test SOURCES colocation_node_config_test.cpp LIBS svr_colocation_core GTest::gmock)
svr_add_test(colocation_parameters_test SOURCES colocation_parameters_test.cpp LIBS svr_colocation_core)
svr_add_test(colocation_node_state_test SOURCES virtual_scan_pairer_test.cpp run_stats_test.cpp
             LIBS svr_colocation_core)
# The node's message conversions (svr_colocation_node, without DDS entities).
if(TARGET svr_colocation_node)
  svr_add_test(colocation_conversions_test SOURCES conversions_test.cpp LIBS svr_colocation_node svr_msgs GTest::gmock)
endif()
