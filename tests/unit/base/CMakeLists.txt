# One executable per unit of svr_base; every TEST is its own ctest entry.
svr_add_test(base_config_test SOURCES config_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_config_record_test SOURCES config_record_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_parameter_docs_test SOURCES parameter_docs_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_logging_test SOURCES logging_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_shutdown_test SOURCES shutdown_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_time_test SOURCES time_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_cli_test SOURCES cli_test.cpp LIBS svr_base GTest::gmock)
svr_add_test(base_systemd_notify_test SOURCES systemd_notify_test.cpp LIBS svr_base GTest::gmock)
