# svr_gateway_core: drive-command arbitration, the gateway's configuration, the `sim` source's
# configuration and real-time pacer (its simulator is svr::sim::PhysicalSim in common/sim), the
# DDS-free part of the `ros2` source and the `replay` source's routing rules.
# No DDS and no IDL types on the link line: the node converts messages. svr_bag has no DDS
# either (its DDS side is svr_bag_dds, linked by the node).
add_library(svr_gateway_core STATIC
  src/command_arbiter.cpp
  src/gateway_config.cpp
  src/gateway_parameters.cpp
  src/real_time_pacer.cpp
  src/replay_routes.cpp
  src/ros2_topic_map.cpp
  src/sim_agents.cpp
  src/sim_source_config.cpp
)
add_library(svr::gateway_core ALIAS svr_gateway_core)

target_include_directories(svr_gateway_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_gateway_core PRIVATE ${SVR_WARNING_FLAGS})
target_link_libraries(svr_gateway_core PUBLIC svr_bag svr_sim svr_vehicle svr_world svr_scenario svr_base Eigen3::Eigen)
