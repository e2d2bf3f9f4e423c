# svr_bag: rosbag2 (sqlite3 storage) bag writer, reader, player schedule, filter, reindex and
# metadata. No DDS: the recorder node hands it serialized CDR payloads.
find_package(SQLite3 REQUIRED)

add_library(svr_bag STATIC
  src/bag_filter.cpp
  src/bag_player.cpp
  src/bag_reader.cpp
  src/bag_writer.cpp
  src/metadata.cpp
)
add_library(svr::bag ALIAS svr_bag)

target_include_directories(svr_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_bag PRIVATE ${SVR_WARNING_FLAGS})
# The public headers expose only the standard library; SQLite and yaml-cpp stay private.
target_link_libraries(svr_bag
  PUBLIC Threads::Threads
  PRIVATE SQLite::SQLite3 yaml-cpp
)

# svr_bag_dds: the DDS side of playing a bag (bag_publisher.h), for `svr bag play`, the sensor
# gateway's replay source and the recorder benchmark. Kept apart so svr_bag links no DDS.
add_library(svr_bag_dds STATIC src/bag_publisher.cpp)
target_link_libraries(svr_bag_dds PUBLIC svr_bag svr_dds)
target_compile_options(svr_bag_dds PRIVATE ${SVR_WARNING_FLAGS})
