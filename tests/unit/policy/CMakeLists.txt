# The driving brain without DDS: the expert and cruise drivers, teleop (svr_policy_core).
svr_add_test(policy_expert_test SOURCES expert_driver_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_teleop_test SOURCES teleop_test.cpp LIBS svr_policy_core GTest::gmock)
