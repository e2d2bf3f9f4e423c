# svr_gateway_core: one executable per unit; every TEST is its own ctest entry.
svr_add_test(gateway_command_arbiter_test SOURCES command_arbiter_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_real_time_pacer_test SOURCES real_time_pacer_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_sim_source_config_test SOURCES sim_source_config_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_sim_agents_test SOURCES sim_agents_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_ros2_topic_map_test SOURCES ros2_topic_map_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_config_test SOURCES gateway_config_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_parameters_test SOURCES gateway_parameters_test.cpp LIBS svr_gateway_core)
svr_add_test(gateway_replay_routes_test SOURCES replay_routes_test.cpp LIBS svr_gateway_core)
# The node's message conversions (svr_gateway_node, with DDS types).
svr_add_test(gateway_conversions_test SOURCES conversions_test.cpp LIBS svr_gateway_node)
