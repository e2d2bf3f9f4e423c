# Code two or more services share. Each module is a static library; only dds/ links Fast DDS.
#   geometry/ svr_geometry  header-only value types (lidar points, poses; Eigen only)
#   base/  svr_base   logging, configuration, time, shutdown signals (no DDS, no messages)
#   msgs/  svr_msgs   message <-> Eigen / OpenCV conversions (IDL types, no DDS entities)
#          svr_msgs_pcl  PointCloud2 <-> PCL, kept apart so PCL headers stay out of the rest
#   dds/   svr_dds    the node wrapper: participant, QoS classes, typed pub/sub, type registry
add_subdirectory(geometry)
add_subdirectory(base)
add_subdirectory(msgs)
add_subdirectory(dds)
# The world engine: world description, ray-cast sensors and the physical world's simulation,
# vehicle models, scenarios. No DDS.
#   bag/      svr_bag      rosbag2 (SQLite3) writer, reader, player schedule, filter, reindex
#   dataset/  svr_dataset  bag -> PNG + CSV training dataset (`svr bag export`)
#   metrics/  svr_metrics  evaluation metrics shared by benchmarks and tools (object deviation)
#   cil/      svr_cil      the CIL network (libtorch): input, loss, save/load, inference
foreach(module world vehicle sim scenario bag dataset metrics cil)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
