add_executable(svr main.cpp topic_commands.cpp)
target_link_libraries(svr PRIVATE svr_dds svr_base CLI11::CLI11)
target_compile_options(svr PRIVATE ${SVR_WARNING_FLAGS})
