# svr_scenario: scripted agents, triggers and collision checks for the paper's scenarios.
add_library(svr_scenario STATIC src/episode_monitor.cpp src/route.cpp src/scenario_loader.cpp src/scenario_runner.cpp)
target_include_directories(svr_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_scenario PUBLIC svr_world svr_vehicle svr_base)
target_compile_options(svr_scenario PRIVATE ${SVR_WARNING_FLAGS})
