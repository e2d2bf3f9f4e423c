# The colocation service's DDS side, its message conversions and its executable.
add_library(svr_colocation_node STATIC colocation_node.cpp conversions.cpp)
target_include_directories(svr_colocation_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_colocation_node PUBLIC svr_colocation_core svr_dds svr_msgs svr_base
                                          PRIVATE svr_scenario svr_world svr_vehicle)
target_compile_options(svr_colocation_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_colocation main.cpp)
target_link_libraries(svr_colocation PRIVATE svr_colocation_node CLI11::CLI11)
target_compile_options(svr_colocation PRIVATE ${SVR_WARNING_FLAGS})
