# One folder per service: <name>/core (library without DDS), <name>/node (DDS wiring),
# main.cpp, README.md. The services arrive with their issues (see docs/architecture.md).
foreach(service sensor_gateway colocation virtual_world synthesis policy recorder)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${service}/CMakeLists.txt)
    add_subdirectory(${service})
  endif()
endforeach()
