# ROS 2 message types (field for field) and SVR's own, generated at build time.
# Adding a type is one line: svr_add_idl(svr_idl <package>/msg/<Name>.idl).
add_library(svr_idl STATIC)

svr_add_idl(svr_idl builtin_interfaces/msg/Time.idl)
svr_add_idl(svr_idl builtin_interfaces/msg/Duration.idl)
svr_add_idl(svr_idl std_msgs/msg/Header.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Point.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Vector3.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Quaternion.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Pose.idl)
svr_add_idl(svr_idl geometry_msgs/msg/PoseStamped.idl)
svr_add_idl(svr_idl geometry_msgs/msg/PoseWithCovariance.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Twist.idl)
svr_add_idl(svr_idl geometry_msgs/msg/TwistWithCovariance.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Transform.idl)
svr_add_idl(svr_idl geometry_msgs/msg/TransformStamped.idl)
svr_add_idl(svr_idl geometry_msgs/msg/Accel.idl)
svr_add_idl(svr_idl sensor_msgs/msg/Imu.idl)
svr_add_idl(svr_idl sensor_msgs/msg/PointField.idl)
svr_add_idl(svr_idl sensor_msgs/msg/PointCloud2.idl)
svr_add_idl(svr_idl sensor_msgs/msg/Image.idl)
svr_add_idl(svr_idl sensor_msgs/msg/CompressedImage.idl)
svr_add_idl(svr_idl sensor_msgs/msg/RegionOfInterest.idl)
svr_add_idl(svr_idl sensor_msgs/msg/CameraInfo.idl)
svr_add_idl(svr_idl nav_msgs/msg/Odometry.idl)
svr_add_idl(svr_idl rosgraph_msgs/msg/Clock.idl)
svr_add_idl(svr_idl tf2_msgs/msg/TFMessage.idl)
svr_add_idl(svr_idl svr_msgs/msg/Counter.idl)
svr_add_idl(svr_idl svr_msgs/msg/Heartbeat.idl)
svr_add_idl(svr_idl svr_msgs/msg/DriveCommand.idl)

svr_finalize_idl(svr_idl)

# Generated headers include each other by package path ("std_msgs/msg/Header.h") and,
# within a package, by bare name ("PointField.h"), which resolves next to the includer.
target_include_directories(svr_idl PUBLIC
  $<BUILD_INTERFACE:${SVR_IDL_GEN_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(svr_idl PUBLIC fastrtps fastcdr)
# fastddsgen output is not ours to keep warnings-clean.
target_compile_options(svr_idl PRIVATE -w)
