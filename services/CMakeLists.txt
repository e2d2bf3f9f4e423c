# One folder per service: <name>/core (library without DDS), <name>/node (DDS wiring),
# main.cpp, README.md. The services arrive with their issues (see docs/architecture.md).
# SVR_SERVICES picks which to build (a robot needs only sensor_gateway and policy).
set(SVR_SERVICES "sensor_gateway;colocation;virtual_world;synthesis;policy;recorder"
    CACHE STRING "Services to build")
foreach(service ${SVR_SERVICES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${service}/CMakeLists.txt)
    add_subdirectory(${service})
  endif()
endforeach()
