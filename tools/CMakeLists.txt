add_subdirectory(svr)
add_subdirectory(demo_sensors)
