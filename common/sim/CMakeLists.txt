# svr_sim: ray-cast sensors of the world engine. The Scene triangulates a svr::world::World
# into an Embree BVH; LidarModel and CameraModel cast rays into it. PhysicalSim drives the robot
# with its sensors in the physical stand-in world (the gateway's sim source and the harness).
# Embree is a PRIVATE dependency: no public header includes it (Scene is a pimpl), so users
# of svr_sim compile without Embree's headers. TBB (which Embree itself needs) runs the
# ray loops on all cores.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED COMPONENTS tbb)

file(GLOB SVR_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(svr_sim STATIC ${SVR_SIM_SOURCES})
add_library(svr::sim ALIAS svr_sim)

target_include_directories(svr_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_sim PRIVATE ${SVR_WARNING_FLAGS})

# svr_world (common/world) is the world description and its road geometry (lane offsets and
# stop lines are triangulated with the same functions agents drive by).
target_link_libraries(svr_sim
  PUBLIC svr_world svr_vehicle svr_geometry Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE embree TBB::tbb Threads::Threads
)
