# Virtual world service: core (the twin, its sensors, pose buffer, static map; no DDS) and,
# when present, node (DDS wiring) and main.
add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node/CMakeLists.txt)
  add_subdirectory(node)
endif()
