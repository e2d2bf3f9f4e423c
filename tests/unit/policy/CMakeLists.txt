# The driving brain without DDS: the route and its progress tracker, the episode monitor
# (svr_scenario), the expert and cruise drivers, teleop (svr_policy_core), and closed loops of
# the shipped scenarios.
svr_add_test(policy_route_test SOURCES route_test.cpp LIBS svr_scenario GTest::gmock)
svr_add_test(policy_episode_monitor_test SOURCES episode_monitor_test.cpp LIBS svr_scenario GTest::gmock)
svr_add_test(policy_expert_test SOURCES expert_driver_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_teleop_test SOURCES teleop_test.cpp LIBS svr_policy_core GTest::gmock)
svr_add_test(policy_closed_loop_test SOURCES closed_loop_test.cpp LIBS svr_policy_core GTest::gmock)
