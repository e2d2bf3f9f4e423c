# svr_recorder_core: the recorder's configuration (which topics, where, the writer's bounds)
# and its parameter descriptions. No DDS: svr_bag has none either.
add_library(svr_recorder_core STATIC src/recorder_config.cpp src/recorder_parameters.cpp)
add_library(svr::recorder_core ALIAS svr_recorder_core)
target_include_directories(svr_recorder_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_recorder_core PUBLIC svr_bag svr_base)
target_compile_options(svr_recorder_core PRIVATE ${SVR_WARNING_FLAGS})
