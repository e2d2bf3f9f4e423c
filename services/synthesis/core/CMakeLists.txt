# svr_synthesis_core: approximate-time frame pairing, the matchers behind one interface (none,
# SIFT+BF, KAZE+BF, ECC, neighbourhood consensus), the motion-aware adaptive filter (MAAF),
# the robust perspective transform with fallbacks, the instance-buffer segmenter and the
# compositor, and what the node keeps between messages (its config from YAML, the virtual
# frame joiner, the latest drive action, the real camera, the run's counters, the AR frame
# saver). No DDS: the
# synthesis node converts messages and calls these.
# The top level finds only core/imgproc/imgcodecs; the registration needs more of OpenCV.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d calib3d video)

add_library(svr_synthesis_core STATIC
  src/ar_frame_saver.cpp
  src/camera_motion.cpp
  src/compositor.cpp
  src/drive_action_latch.cpp
  src/frame_pairer.cpp
  src/image_checks.cpp
  src/matcher.cpp
  src/motion_filter.cpp
  src/nc_matcher.cpp
  src/real_camera.cpp
  src/robust_transform.cpp
  src/run_stats.cpp
  src/segmenter.cpp
  src/synthesis_node_config.cpp
  src/synthesis_parameters.cpp
  src/synthesizer.cpp
  src/virtual_frame_joiner.cpp
)
add_library(svr::synthesis_core ALIAS svr_synthesis_core)
target_include_directories(svr_synthesis_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Public headers use only OpenCV core, Eigen and svr_base (ConfigNode); features2d, calib3d and
# video stay private.
target_link_libraries(svr_synthesis_core
  PUBLIC svr_base svr_geometry Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_features2d opencv_calib3d opencv_video)
target_compile_options(svr_synthesis_core PRIVATE ${SVR_WARNING_FLAGS})
