# One executable per svr/msgs header.
svr_add_test(msgs_time_test SOURCES time_test.cpp LIBS svr_msgs GTest::gmock)
svr_add_test(msgs_geometry_test SOURCES geometry_test.cpp LIBS svr_msgs GTest::gmock)
svr_add_test(msgs_image_test SOURCES image_test.cpp LIBS svr_msgs GTest::gmock)
svr_add_test(msgs_pointcloud2_test SOURCES pointcloud2_test.cpp LIBS svr_msgs GTest::gmock)
svr_add_test(msgs_pointcloud2_pcl_test SOURCES pointcloud2_pcl_test.cpp LIBS svr_msgs_pcl GTest::gmock)
svr_add_test(msgs_laser_scan_test SOURCES laser_scan_test.cpp LIBS svr_msgs GTest::gmock)
svr_add_test(msgs_sensor_info_test SOURCES sensor_info_test.cpp LIBS svr_msgs GTest::gmock)
