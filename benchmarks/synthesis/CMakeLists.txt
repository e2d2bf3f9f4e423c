# Synthesis (issue 7): the paper's Table I on the shipped worlds, every registration method.
# Rewrites the "## Synthesis" section of docs/benchmarks.md with --write-docs.
add_executable(svr_bench_synthesis bench_synthesis.cpp)
target_link_libraries(svr_bench_synthesis PRIVATE svr_synthesis_core svr_metrics svr_sim svr_world svr_vehicle
                      svr_bench_support CLI11::CLI11 opencv_imgcodecs opencv_imgproc opencv_calib3d)
target_compile_options(svr_bench_synthesis PRIVATE ${SVR_WARNING_FLAGS})
target_compile_definitions(svr_bench_synthesis PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
