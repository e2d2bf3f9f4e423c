# svr_cil: the CIL network library. The first four need no torch; the rest build and train
# the reduced network on one thread (each test a few seconds).
svr_add_test(cil_input_test SOURCES input_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_command_test SOURCES command_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_network_config_test SOURCES network_config_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_post_processing_test SOURCES post_processing_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_network_test SOURCES network_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_loss_test SOURCES loss_test.cpp LIBS svr_cil GTest::gmock)
svr_add_test(cil_model_io_test SOURCES model_io_test.cpp LIBS svr_cil svr_base GTest::gmock)
# The trainer: datasets and augmentation need no torch; the trainer tests train width-1/16
# networks on generated 24-frame datasets (a second or two each).
svr_add_test(cil_training_dataset_test SOURCES training_dataset_test.cpp LIBS svr_cil opencv_imgcodecs opencv_imgproc GTest::gmock)
svr_add_test(cil_augmentation_test SOURCES augmentation_test.cpp LIBS svr_cil opencv_imgcodecs opencv_imgproc GTest::gmock)
svr_add_test(cil_trainer_test SOURCES trainer_test.cpp LIBS svr_cil svr_base opencv_imgcodecs GTest::gmock)
# Grad-CAM: random tiny networks, and one trained for 200 steps to brake for a red square
# (about 3 s).
svr_add_test(cil_grad_cam_test SOURCES grad_cam_test.cpp LIBS svr_cil opencv_imgproc GTest::gmock)
# `svr train` end to end, as a user runs the executable (kept here beside the trainer's other
# tests rather than in tests/integration).
if(TARGET svr)
  svr_add_test(cil_cli_train_test SOURCES cli_train_test.cpp LIBS svr_cil opencv_imgcodecs GTest::gmock)
  add_dependencies(cil_cli_train_test svr)
  svr_add_test(cil_cli_grad_cam_test SOURCES cli_grad_cam_test.cpp LIBS svr_cil opencv_imgcodecs GTest::gmock)
  add_dependencies(cil_cli_grad_cam_test svr)
endif()
