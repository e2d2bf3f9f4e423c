# One executable per unit of svr_bag; every TEST is its own ctest entry. The tests open the
# .db3 files with the SQLite C API and metadata.yaml with yaml-cpp, as ROS 2 would.
find_package(SQLite3 REQUIRED)
set(svr_bag_test_libs svr_bag SQLite::SQLite3 yaml-cpp GTest::gmock)
svr_add_test(bag_writer_test SOURCES bag_writer_test.cpp LIBS ${svr_bag_test_libs})
svr_add_test(bag_reader_test SOURCES bag_reader_test.cpp LIBS ${svr_bag_test_libs})
svr_add_test(bag_crash_test SOURCES bag_crash_test.cpp LIBS ${svr_bag_test_libs})
svr_add_test(bag_player_test SOURCES bag_player_test.cpp LIBS ${svr_bag_test_libs})
svr_add_test(bag_filter_test SOURCES bag_filter_test.cpp LIBS ${svr_bag_test_libs})
svr_add_test(bag_metadata_test SOURCES metadata_test.cpp LIBS ${svr_bag_test_libs})
