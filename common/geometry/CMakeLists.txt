# svr_geometry: header-only value types shared by cores and conversions (Eigen only).
add_library(svr_geometry INTERFACE)
target_include_directories(svr_geometry INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_geometry INTERFACE Eigen3::Eigen)
