# One executable per unit of svr_recorder_core; every TEST is its own ctest entry. The tests
# open the .db3 files with the SQLite C API and metadata.yaml with yaml-cpp, as ROS 2 would.
find_package(SQLite3 REQUIRED)
set(svr_recorder_test_libs svr_recorder_core SQLite::SQLite3 yaml-cpp GTest::gmock)
svr_add_test(recorder_bag_writer_test SOURCES bag_writer_test.cpp LIBS ${svr_recorder_test_libs})
svr_add_test(recorder_bag_reader_test SOURCES bag_reader_test.cpp LIBS ${svr_recorder_test_libs})
svr_add_test(recorder_bag_crash_test SOURCES bag_crash_test.cpp LIBS ${svr_recorder_test_libs})
svr_add_test(recorder_bag_player_test SOURCES bag_player_test.cpp LIBS ${svr_recorder_test_libs})
svr_add_test(recorder_bag_filter_test SOURCES bag_filter_test.cpp LIBS ${svr_recorder_test_libs})
svr_add_test(recorder_dataset_export_test SOURCES dataset_export_test.cpp
             LIBS svr_dataset svr_dds svr_msgs svr_idl opencv_imgcodecs opencv_imgproc yaml-cpp GTest::gmock)
