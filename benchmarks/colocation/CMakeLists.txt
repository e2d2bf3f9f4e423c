# Colocation: the paper's experiment 1 on both worlds, every method on the same
# drives. Rewrites the "## Colocation" section of docs/benchmarks.md with --write-docs and
# draws the error-over-time plot with --plot.
if(TARGET svr_eval_colocation)
  add_executable(svr_bench_colocation bench_colocation.cpp)
  target_link_libraries(svr_bench_colocation PRIVATE svr_eval_colocation svr_bench_support CLI11::CLI11
                                                     opencv_core opencv_imgproc opencv_imgcodecs)
  target_compile_options(svr_bench_colocation PRIVATE ${SVR_WARNING_FLAGS})
  target_compile_definitions(svr_bench_colocation PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
