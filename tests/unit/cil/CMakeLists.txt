# svr_cil: the CIL network library.
svr_add_test(cil_input_test SOURCES input_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_command_test SOURCES command_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_network_config_test SOURCES network_config_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_post_processing_test SOURCES post_processing_test.cpp LIBS svr_cil GTest::gmock)
