add_executable(svr main.cpp bag_commands.cpp topic_commands.cpp world_commands.cpp top_down_map.cpp)
target_link_libraries(svr PRIVATE svr_dds svr_base svr_recorder_core svr_sim svr_scenario svr_world svr_vehicle CLI11::CLI11
                                  opencv_imgcodecs opencv_imgproc)
target_compile_options(svr PRIVATE ${SVR_WARNING_FLAGS})
