add_library(svr_dds STATIC
  src/domain.cpp
  src/dynamic_printer.cpp
  src/node.cpp
  src/qos.cpp
  src/raw_type.cpp
  src/timer.cpp
  src/topic_names.cpp
  src/topics.cpp
  src/type_registry.cpp)
target_include_directories(svr_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_dds PUBLIC svr_idl svr_base fastrtps fastcdr spdlog::spdlog Threads::Threads)
target_compile_options(svr_dds PRIVATE ${SVR_WARNING_FLAGS})
