# svr_metrics: the object deviation (OD) of docs/synthesis.md, header-only (Eigen),
# shared by the synthesis benchmark (Table I) and `svr bag synthesis-deviation` (the main
# job's closed-loop figure), which the svr CLI builds even without the synthesis service.
add_library(svr_metrics INTERFACE)
target_include_directories(svr_metrics INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_metrics INTERFACE Eigen3::Eigen)
