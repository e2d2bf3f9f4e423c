# svr_dataset: bag -> PNG + CSV export, on bags the test writes with svr_bag.
svr_add_test(dataset_export_test SOURCES dataset_export_test.cpp
             LIBS svr_dataset svr_bag svr_dds svr_msgs svr_idl opencv_imgcodecs opencv_imgproc yaml-cpp GTest::gmock)
target_include_directories(dataset_export_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../bag)
