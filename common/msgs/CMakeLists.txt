# svr_msgs: IDL message <-> Eigen / OpenCV / plain-struct conversions. No DDS entities, no PCL.
add_library(svr_msgs STATIC
  src/geometry.cpp
  src/image.cpp
  src/laser_scan.cpp
  src/pointcloud2.cpp
  src/sensor_info.cpp
  src/time.cpp)
target_include_directories(svr_msgs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_msgs PUBLIC svr_idl svr_geometry Eigen3::Eigen opencv_core opencv_imgproc)
target_compile_options(svr_msgs PRIVATE ${SVR_WARNING_FLAGS})

# svr_msgs_pcl: PointCloud2 <-> pcl::PointCloud, on top of svr_msgs's reader and writer.
# Kept apart so that only code that asks for PCL compiles PCL headers.
find_package(PCL 1.13 REQUIRED COMPONENTS common)
add_library(svr_msgs_pcl STATIC src/pointcloud2_pcl.cpp)
target_link_libraries(svr_msgs_pcl PUBLIC svr_msgs pcl_common)
target_compile_options(svr_msgs_pcl PRIVATE ${SVR_WARNING_FLAGS})
