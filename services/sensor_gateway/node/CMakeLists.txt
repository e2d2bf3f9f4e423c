# The gateway's DDS side: command intake and arbitration, sim, ros2 and replay sources, and the
# message conversions between them and the core.
add_library(svr_gateway_node STATIC command_intake.cpp conversions.cpp gateway_node.cpp replay_source.cpp ros2_source.cpp)
target_include_directories(svr_gateway_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_gateway_node PUBLIC svr_gateway_core svr_dds svr_msgs svr_base PRIVATE svr_bag svr_bag_dds)
target_compile_options(svr_gateway_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_sensor_gateway main.cpp)
target_link_libraries(svr_sensor_gateway PRIVATE svr_gateway_node CLI11::CLI11)
target_compile_options(svr_sensor_gateway PRIVATE ${SVR_WARNING_FLAGS})
