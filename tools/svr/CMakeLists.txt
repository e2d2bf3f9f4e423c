add_executable(svr main.cpp bag_commands.cpp bag_poses.cpp plot_commands.cpp synthesis_commands.cpp topic_commands.cpp world_commands.cpp top_down_map.cpp)
# `svr bag export` needs the recorder's dataset library even in builds without the recorder
# service (SVR_SERVICES), as the gateway-only build still gets recorder/core.
if(NOT TARGET svr_dataset)
  add_subdirectory(${PROJECT_SOURCE_DIR}/services/recorder/export ${CMAKE_CURRENT_BINARY_DIR}/dataset)
endif()
# `svr bag synthesis-deviation` computes OD as the synthesis benchmark does (header-only).
if(NOT TARGET svr_synthesis_metrics)
  add_subdirectory(${PROJECT_SOURCE_DIR}/services/synthesis/metrics ${CMAKE_CURRENT_BINARY_DIR}/synthesis_metrics)
endif()
target_link_libraries(svr PRIVATE svr_synthesis_metrics svr_dds svr_base svr_msgs svr_recorder_core svr_dataset svr_sim svr_scenario svr_world svr_vehicle
                                  CLI11::CLI11 opencv_imgcodecs opencv_imgproc)
target_compile_options(svr PRIVATE ${SVR_WARNING_FLAGS})
