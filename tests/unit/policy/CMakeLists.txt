# The driving brain without DDS: the expert and cruise drivers, teleop, the node's config and
# what a control tick does (svr_policy_core).
svr_add_test(policy_expert_test SOURCES expert_driver_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_teleop_test SOURCES teleop_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_config_test SOURCES policy_node_config_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_parameters_test SOURCES policy_parameters_test.cpp LIBS svr_policy_core)
svr_add_test(policy_control_state_test SOURCES control_state_test.cpp LIBS svr_policy_core GTest::gmock)
# The node's message conversions (svr_policy_node, without DDS entities).
if(TARGET svr_policy_node)
  svr_add_test(policy_conversions_test SOURCES conversions_test.cpp LIBS svr_policy_node svr_msgs GTest::gmock)
endif()
# The learned driver on a small seeded network the test saves itself (svr_policy_cil, torch).
svr_add_test(policy_cil_test SOURCES cil_policy_test.cpp LIBS svr_policy_cil GTest::gmock)
