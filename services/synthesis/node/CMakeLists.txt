# The synthesis service's DDS side (message conversions, SynthesisNode) and its executable.
add_library(svr_synthesis_node STATIC conversions.cpp synthesis_node.cpp)
target_include_directories(svr_synthesis_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svr_synthesis_node PUBLIC svr_synthesis_core svr_dds svr_msgs svr_base
                                         PRIVATE opencv_imgproc)
target_compile_options(svr_synthesis_node PRIVATE ${SVR_WARNING_FLAGS})

add_executable(svr_synthesis main.cpp)
target_link_libraries(svr_synthesis PRIVATE svr_synthesis_node CLI11::CLI11)
target_compile_options(svr_synthesis PRIVATE ${SVR_WARNING_FLAGS})
