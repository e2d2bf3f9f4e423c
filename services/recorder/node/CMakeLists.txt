# The recorder's DDS side: discovery-driven raw subscriptions feeding the storage core.
add_library(svr_recorder_node STATIC recorder_node.cpp)
target_include_directories(svr_recorder_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_recorder_node PUBLIC svr_recorder_core svr_bag svr_dds svr_base)
target_compile_options(svr_recorder_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_recorder main.cpp)
target_link_libraries(svr_recorder PRIVATE svr_recorder_node CLI11::CLI11)
target_compile_options(svr_recorder PRIVATE ${SVR_WARNING_FLAGS})
