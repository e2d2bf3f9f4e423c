# One executable per svr/vehicle header; every TEST is its own ctest entry.
svr_add_test(vehicle_bicycle_test SOURCES bicycle_test.cpp LIBS svr_vehicle GTest::gmock)
svr_add_test(vehicle_footprint_test SOURCES footprint_test.cpp LIBS svr_vehicle GTest::gmock)
svr_add_test(vehicle_imu_model_test SOURCES imu_model_test.cpp LIBS svr_vehicle GTest::gmock)
svr_add_test(vehicle_wheel_odometry_test SOURCES wheel_odometry_test.cpp LIBS svr_vehicle GTest::gmock)
