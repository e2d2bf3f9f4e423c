add_executable(svr_demo_sensors main.cpp)
target_link_libraries(svr_demo_sensors PRIVATE svr_dds svr_msgs svr_base CLI11::CLI11)
target_compile_options(svr_demo_sensors PRIVATE ${SVR_WARNING_FLAGS})
