# svr_vehicle: the car-like robot of the world engine (issue 3). Kinematic Ackermann bicycle
# model, 2-D collision footprints, IMU and wheel-odometry sensor models. Eigen only: no DDS,
# no OpenCV, no other svr module besides the header-only geometry types.
add_library(svr_vehicle STATIC
  src/bicycle.cpp
  src/footprint.cpp
  src/imu_model.cpp
  src/normal_sampler.cpp
  src/wheel_odometry.cpp
)
add_library(svr::vehicle ALIAS svr_vehicle)

target_include_directories(svr_vehicle PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_vehicle PRIVATE ${SVR_WARNING_FLAGS})
target_link_libraries(svr_vehicle PUBLIC Eigen3::Eigen svr_geometry)
