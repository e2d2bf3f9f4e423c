# svr_recorder_core: rosbag2 (sqlite3 storage) bag writer, reader and reindex. No DDS: the
# recorder node hands it serialized CDR payloads.
find_package(SQLite3 REQUIRED)

add_library(svr_recorder_core STATIC
  src/bag_filter.cpp
  src/bag_player.cpp
  src/bag_reader.cpp
  src/bag_writer.cpp
  src/metadata.cpp
)
add_library(svr::recorder_core ALIAS svr_recorder_core)

target_include_directories(svr_recorder_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_recorder_core PRIVATE ${SVR_WARNING_FLAGS})
# The public headers expose only the standard library; SQLite and yaml-cpp stay private.
target_link_libraries(svr_recorder_core
  PUBLIC Threads::Threads
  PRIVATE SQLite::SQLite3 yaml-cpp
)
