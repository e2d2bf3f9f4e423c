find_package(GTest REQUIRED)
include(GoogleTest)

# svr_add_test(<name> SOURCES ... LIBS ...): one GoogleTest executable, each TEST a ctest entry.
function(svr_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_compile_options(${name} PRIVATE ${SVR_WARNING_FLAGS})
  target_compile_definitions(${name} PRIVATE SVR_SOURCE_DIR="${CMAKE_SOURCE_DIR}" SVR_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endfunction()

foreach(dir unit/base unit/msgs unit/dds unit/world unit/sim unit/vehicle unit/scenario unit/recorder
            unit/sensor_gateway unit/virtual_world unit/policy integration interop)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
