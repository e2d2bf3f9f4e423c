# The in-process loop harness and the colocation evaluation on the simulated robot.
if(TARGET svr_eval_colocation)
  svr_add_test(eval_colocation_evaluation_test SOURCES colocation_evaluation_test.cpp LIBS svr_eval_colocation)
endif()
svr_add_test(eval_closed_loop_test SOURCES closed_loop_test.cpp LIBS svr_eval GTest::gmock)
svr_add_test(eval_delayed_policy_test SOURCES delayed_policy_test.cpp LIBS svr_eval)
svr_add_test(eval_steering_noise_test SOURCES steering_noise_test.cpp LIBS svr_eval)
svr_add_test(eval_stop_and_go_test SOURCES stop_and_go_test.cpp LIBS svr_eval)
svr_add_test(eval_data_variation_test SOURCES data_variation_test.cpp LIBS svr_eval GTest::gmock)
if(TARGET svr_eval_camera)
  svr_add_test(eval_camera_pipeline_test SOURCES camera_pipeline_test.cpp
               LIBS svr_eval_camera svr_virtual_world_core opencv_imgproc)
  svr_add_test(eval_bag_datasets_test SOURCES bag_datasets_test.cpp
               LIBS svr_eval_bag svr_bag svr_dds svr_msgs svr_idl opencv_imgcodecs GTest::gmock)
  svr_add_test(eval_policy_evaluation_test SOURCES policy_evaluation_test.cpp LIBS svr_eval_policy GTest::gmock)
  svr_add_test(eval_dataset_builder_test SOURCES dataset_builder_test.cpp
               LIBS svr_eval_camera opencv_imgcodecs yaml-cpp GTest::gmock)
endif()
# A CilPolicy (svr_policy_cil, torch) fed by the camera pipeline in the loop harness.
if(TARGET svr_eval_camera AND TARGET svr_policy_cil)
  svr_add_test(eval_cil_closed_loop_test SOURCES cil_closed_loop_test.cpp LIBS svr_eval_camera svr_policy_cil)
endif()
