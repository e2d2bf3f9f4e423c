# svr_sim: one executable per unit; every TEST is its own ctest entry.
svr_add_test(sim_obj_reader_test SOURCES obj_reader_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_agent_mesh_test SOURCES agent_mesh_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_scene_test SOURCES scene_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_lidar_test SOURCES lidar_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_camera_test SOURCES camera_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_physical_sim_test SOURCES physical_sim_test.cpp LIBS svr_sim GTest::gmock)
svr_add_test(sim_physical_obstacles_test SOURCES physical_obstacles_test.cpp LIBS svr_sim GTest::gmock)
