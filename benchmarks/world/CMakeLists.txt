# World engine sensors (issue 3): scene build, lidar scan and camera frame times, and scaling
# with the number of objects. Rewrites the "## World engine sensors" section of
# docs/benchmarks.md with --write-docs.
add_executable(svr_bench_world bench_world_sensors.cpp)
target_link_libraries(svr_bench_world PRIVATE svr_sim svr_world svr_bench_support CLI11::CLI11 opencv_imgcodecs)
target_compile_options(svr_bench_world PRIVATE ${SVR_WARNING_FLAGS})
# The deployed world files are found relative to the source tree by default (--worlds-dir).
target_compile_definitions(svr_bench_world PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
