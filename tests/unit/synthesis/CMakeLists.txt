# The synthesis core without DDS: pairing, matchers, MAAF, robust transform and fallbacks,
# segmentation, compositing, the whole pipeline, the config loader and what the node keeps
# between messages. Registration tests render a shipped world with svr_sim to have realistic
# images.
svr_add_test(synthesis_pairing_test SOURCES frame_pairer_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_registration_test SOURCES registration_test.cpp test_images.cpp
             LIBS svr_synthesis_core svr_sim svr_world GTest::gmock)
svr_add_test(synthesis_nc_matcher_test SOURCES nc_matcher_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_motion_filter_test SOURCES motion_filter_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_camera_motion_test SOURCES camera_motion_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_robust_transform_test SOURCES robust_transform_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_compositor_test SOURCES compositor_test.cpp segmenter_test.cpp
             LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_synthesizer_test SOURCES synthesizer_test.cpp test_images.cpp
             LIBS svr_synthesis_core svr_sim svr_world GTest::gmock)
svr_add_test(synthesis_config_test SOURCES synthesis_node_config_test.cpp LIBS svr_synthesis_core GTest::gmock)
svr_add_test(synthesis_parameters_test SOURCES synthesis_parameters_test.cpp LIBS svr_synthesis_core)
svr_add_test(synthesis_node_state_test SOURCES virtual_frame_joiner_test.cpp drive_action_latch_test.cpp
             real_camera_test.cpp run_stats_test.cpp ar_frame_saver_test.cpp newest_slot_test.cpp
             LIBS svr_synthesis_core opencv_imgcodecs GTest::gmock)
# The node's message conversions (svr_synthesis_node, without DDS entities).
if(TARGET svr_synthesis_node)
  svr_add_test(synthesis_conversions_test SOURCES conversions_test.cpp LIBS svr_synthesis_node svr_msgs GTest::gmock)
endif()
