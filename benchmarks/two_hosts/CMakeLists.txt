# Two hosts (issue 8): the closed loop across two network namespaces, latency per path.
add_executable(svr_bench_two_hosts bench_two_hosts.cpp)
target_link_libraries(svr_bench_two_hosts PRIVATE svr_dds svr_base svr_bench_support CLI11::CLI11)
target_compile_options(svr_bench_two_hosts PRIVATE ${SVR_WARNING_FLAGS})
target_compile_definitions(svr_bench_two_hosts PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                       SVR_BINARY_DIR="${CMAKE_BINARY_DIR}")
if(TARGET svr_sensor_gateway AND TARGET svr_virtual_world AND TARGET svr_policy AND TARGET svr_recorder
   AND TARGET svr_synthesis)
  add_dependencies(svr_bench_two_hosts svr_sensor_gateway svr_virtual_world svr_policy svr_recorder svr_synthesis)
endif()
