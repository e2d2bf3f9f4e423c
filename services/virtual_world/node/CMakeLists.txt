# The virtual world's DDS side: ticks, renders and scenario outcome.
add_library(svr_virtual_world_node STATIC conversions.cpp virtual_world_node.cpp)
target_include_directories(svr_virtual_world_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_virtual_world_node PUBLIC svr_virtual_world_core svr_scenario svr_dds svr_msgs svr_base)
target_compile_options(svr_virtual_world_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_virtual_world main.cpp)
target_link_libraries(svr_virtual_world PRIVATE svr_virtual_world_node CLI11::CLI11)
target_compile_options(svr_virtual_world PRIVATE ${SVR_WARNING_FLAGS})
