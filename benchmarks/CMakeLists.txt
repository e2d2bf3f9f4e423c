# Benchmark programs. Each prints its table and, with --write-docs, rewrites its own section
# of docs/benchmarks.md.

# Shared by all benchmarks: each rewrites its own section of docs/benchmarks.md; children
# processes; the latency benchmarks' stamps, percentiles and sim clock.
add_library(svr_bench_support STATIC support/docs_section.cpp support/child_process.cpp support/latency.cpp
            support/machine.cpp)
target_include_directories(svr_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_options(svr_bench_support PRIVATE ${SVR_WARNING_FLAGS})

# DDS transport: PointCloud2 latency/throughput between two processes, wrapper vs bare Fast DDS.
add_executable(svr_bench_dds
  dds_latency.cpp
  dds_latency_process.cpp
  dds_latency_report.cpp
  dds_latency_transport.cpp)
target_link_libraries(svr_bench_dds PRIVATE svr_dds svr_base svr_bench_support CLI11::CLI11)
target_compile_options(svr_bench_dds PRIVATE ${SVR_WARNING_FLAGS})

# World engine sensors (issue 3): scene build, lidar scan and camera frame times.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/world/CMakeLists.txt)
  add_subdirectory(world)
endif()

# Closed loop (issue 4): gateway, virtual world and policy processes at real-time factor 1.
add_subdirectory(closed_loop)
add_subdirectory(recorder)
# Two hosts (issue 8): robot and workstation in two network namespaces.
add_subdirectory(two_hosts)
# CIL inference (learned policy): the network's per-frame time on one thread.
add_subdirectory(policy)

# Colocation (issue 6) and synthesis (issue 7): the paper's experiments 1 and 2.
foreach(bench colocation synthesis)
  if(bench IN_LIST SVR_SERVICES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${bench}/CMakeLists.txt)
    add_subdirectory(${bench})
  endif()
endforeach()
