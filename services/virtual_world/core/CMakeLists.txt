# svr_virtual_world_core: the digital twin (scenario world + scripted agents in an Embree
# scene), its noise-free lidar and camera, the ego pose buffer, the static map sampler, a
# ground-truth passthrough stand-in for colocation, the scenario session (twin + episode
# monitor on the service's ticks) and its summary, and the service's config file. No DDS: the node converts and publishes.
add_library(svr_virtual_world_core STATIC
  src/passthrough_colocation.cpp
  src/passthrough_feed.cpp
  src/pose_buffer.cpp
  src/render_requests.cpp
  src/scenario_session.cpp
  src/scenario_summary.cpp
  src/static_map_sampler.cpp
  src/virtual_world.cpp
  src/virtual_world_config.cpp
  src/virtual_world_node_config.cpp
  src/virtual_world_parameters.cpp
)
add_library(svr::virtual_world_core ALIAS svr_virtual_world_core)

target_include_directories(svr_virtual_world_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_virtual_world_core PRIVATE ${SVR_WARNING_FLAGS})
target_link_libraries(svr_virtual_world_core
  PUBLIC svr_scenario svr_sim svr_world svr_vehicle svr_base Eigen3::Eigen opencv_core
  PRIVATE yaml-cpp
)
