# Bags read by software nobody here wrote (npm packages installed by the test itself).
add_executable(svr_interop_fixture make_fixture_bag.cpp)
target_link_libraries(svr_interop_fixture PRIVATE svr_bag svr_msgs svr_dds)
target_compile_options(svr_interop_fixture PRIVATE ${SVR_WARNING_FLAGS})
add_test(NAME interop.foxglove_rosbag2_reads_svr_bags
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_interop.sh ${CMAKE_BINARY_DIR} $<TARGET_FILE:svr_interop_fixture>)
set_tests_properties(interop.foxglove_rosbag2_reads_svr_bags PROPERTIES TIMEOUT 300)
