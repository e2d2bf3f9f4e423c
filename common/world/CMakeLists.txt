# svr_world: the world description as data (issue 3). Plain structs, the YAML loader, lane
# geometry and the physical-world perturbation. Eigen only: no DDS, no Embree, no OpenCV.
add_library(svr_world STATIC
  src/agent_appearance.cpp
  src/perturbation.cpp
  src/road_geometry.cpp
  src/world.cpp
  src/world_loader.cpp
  src/world_parse.cpp
)
add_library(svr::world ALIAS svr_world)

target_include_directories(svr_world PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_world PUBLIC svr_base svr_geometry Eigen3::Eigen)
target_compile_options(svr_world PRIVATE ${SVR_WARNING_FLAGS})
