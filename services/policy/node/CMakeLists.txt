# The policy's DDS side: the driver at its control rate (the cil driver at the camera's), the
# route planner's command, and the message conversions between them and the core.
add_library(svr_policy_node STATIC conversions.cpp policy_node.cpp)
target_include_directories(svr_policy_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_policy_node PUBLIC svr_policy_core svr_policy_cil svr_dds svr_msgs svr_base
                                      PRIVATE opencv_imgproc)
target_compile_options(svr_policy_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_policy main.cpp)
target_link_libraries(svr_policy PRIVATE svr_policy_node CLI11::CLI11)
target_compile_options(svr_policy PRIVATE ${SVR_WARNING_FLAGS})
