# svr_base: configuration (and its generated parameter tables), logging, time, shutdown signals
# and common CLI options.
# No DDS and no message types: every service and tool can link it.
add_library(svr_base STATIC
  src/cli.cpp
  src/config.cpp
  src/logging.cpp
  src/parameter_docs.cpp
  src/shutdown.cpp
  src/systemd_notify.cpp
  src/time.cpp
)
add_library(svr::base ALIAS svr_base)

target_include_directories(svr_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(svr_base PRIVATE ${SVR_WARNING_FLAGS})

# logging.h exposes spdlog types, cli.h is used together with CLI11, shutdown.h owns a
# std::thread. config.h keeps yaml-cpp out of its interface, hence PRIVATE (a static
# library still passes it on to the final link).
target_link_libraries(svr_base
  PUBLIC spdlog::spdlog CLI11::CLI11 Threads::Threads
  PRIVATE yaml-cpp
)

# sd_notify for Type=notify units (readiness, watchdog, stopping); a no-op outside systemd.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET GLOBAL libsystemd)
target_link_libraries(svr_base PRIVATE PkgConfig::LIBSYSTEMD)
