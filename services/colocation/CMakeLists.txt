# Colocation service (LIS): core (the drift-aware lidar-inertial filter; no DDS) and, when
# present, node (DDS wiring) and main.
add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node/CMakeLists.txt)
  add_subdirectory(node)
endif()
# The paper's experiment 1 on the simulated robot (for the benchmark and tests): needs the
# gateway's physical sim, the virtual world's static map and passthrough, the expert driver.
if("sensor_gateway" IN_LIST SVR_SERVICES AND "virtual_world" IN_LIST SVR_SERVICES AND "policy" IN_LIST SVR_SERVICES)
  add_subdirectory(eval)
endif()
