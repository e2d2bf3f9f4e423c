# The recorder core without DDS: its parameter table (the recorder's behaviour is tested with
# DDS in tests/integration).
svr_add_test(recorder_parameters_test SOURCES recorder_parameters_test.cpp LIBS svr_recorder_core)
