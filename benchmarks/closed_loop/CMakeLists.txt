# Closed loop (issue 4): the three services as processes, rates, real-time factor, latency.
add_executable(svr_bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(svr_bench_closed_loop PRIVATE svr_dds svr_base svr_bench_support CLI11::CLI11)
target_compile_options(svr_bench_closed_loop PRIVATE ${SVR_WARNING_FLAGS})
target_compile_definitions(svr_bench_closed_loop PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                         SVR_BINARY_DIR="${CMAKE_BINARY_DIR}")
if(TARGET svr_sensor_gateway AND TARGET svr_virtual_world AND TARGET svr_policy)
  add_dependencies(svr_bench_closed_loop svr_sensor_gateway svr_virtual_world svr_policy)
endif()
