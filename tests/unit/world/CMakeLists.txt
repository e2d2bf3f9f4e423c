# One executable per unit of svr_world; every TEST is its own ctest entry.
svr_add_test(world_model_test SOURCES world_test.cpp LIBS svr_world GTest::gmock)
svr_add_test(world_loader_test SOURCES world_loader_test.cpp LIBS svr_world GTest::gmock)
svr_add_test(world_road_geometry_test SOURCES road_geometry_test.cpp LIBS svr_world GTest::gmock)
svr_add_test(world_perturbation_test SOURCES perturbation_test.cpp LIBS svr_world GTest::gmock)
svr_add_test(world_agent_appearance_test SOURCES agent_appearance_test.cpp LIBS svr_world GTest::gmock)
