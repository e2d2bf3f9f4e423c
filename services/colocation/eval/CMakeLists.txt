# svr_colocation_eval: every colocation method on one simulated drive, scored against the
# simulator's truth (VR matching error, virtual-pose error, ATE, latency).
add_library(svr_colocation_eval STATIC src/evaluation.cpp)
target_include_directories(svr_colocation_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_colocation_eval
  PUBLIC svr_colocation_core
  PRIVATE svr_gateway_core svr_virtual_world_core svr_policy_core svr_scenario svr_sim svr_world svr_vehicle)
target_compile_options(svr_colocation_eval PRIVATE ${SVR_WARNING_FLAGS})
