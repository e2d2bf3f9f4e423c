# Recorder (issue 5): svr_recorder as a process under the closed-loop and the stress load
# (throughput, loss, queue), and bag play timing. Rewrites the "## Recorder" section of
# docs/benchmarks.md with --write-docs.
if(TARGET svr_recorder)
  add_executable(svr_bench_recorder bench_recorder.cpp)
  target_link_libraries(svr_bench_recorder PRIVATE svr_bag svr_bag_dds svr_dds svr_msgs svr_base svr_bench_support
                                                   CLI11::CLI11)
  target_compile_options(svr_bench_recorder PRIVATE ${SVR_WARNING_FLAGS})
  target_compile_definitions(svr_bench_recorder PRIVATE SVR_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(svr_bench_recorder svr_recorder)
endif()
