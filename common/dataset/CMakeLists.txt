# svr_dataset: the CIL training dataset layout (DatasetWriter) and `svr bag export`, a bag -> PNG + CSV training dataset for the CIL policy. It
# decodes the bag's CDR with the generated types (svr_idl; svr_dds for cdr.h, no DDS entities) and writes PNGs
# with OpenCV (DatasetWriter: the one writer of the layout, also for `svr dataset build`).
add_library(svr_dataset STATIC src/dataset_export.cpp src/dataset_writer.cpp src/label_tracker.cpp)
add_library(svr::dataset ALIAS svr_dataset)
target_include_directories(svr_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_dataset PRIVATE ${SVR_WARNING_FLAGS})
target_link_libraries(svr_dataset
  PUBLIC svr_bag svr_base opencv_core
  PRIVATE svr_dds svr_msgs svr_idl opencv_imgproc opencv_imgcodecs yaml-cpp
)
