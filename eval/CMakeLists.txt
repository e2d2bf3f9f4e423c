# The in-process loop harness and the evaluations built on it. Service cores are used through
# their public headers only (docs/architecture.md, "The dependency rule").
#   svr_eval             closed_loop.h: the physical world (svr::sim::PhysicalSim), the
#                        scenario's agents, a policy and the episode monitor, stepped at a
#                        fixed rate without DDS; delayed_policy.h: a driver that sees late and
#                        decides less often, as on a loaded machine; steering_noise.h: CIL's
#                        steering perturbations for recovery data, the driver's command kept;
#                        data_variation.h: seeded scenario, appearance and twin-pose variation
#   svr_eval_colocation  colocation_evaluation.h: every colocation method on one drive of the
#                        harness, scored against the simulator's truth (experiment 1)
#   svr_eval_camera      camera_pipeline.h: per real camera frame, the twin rendered with the
#                        agents from the ego's pose, the AR image of the synthesis core, labels;
#                        dataset_builder.h: the CIL training datasets (real, virtual, no
#                        registration, SVR, enhanced SVR) from drives of the expert
#   svr_eval_bag         bag_datasets.h: the same variants offline from one recorded bag
#   svr_eval_policy      policy_evaluation.h: the paper's closed-loop protocol for a driver
#                        (interventions, missed turns, collision-avoidance success)
add_library(svr_eval STATIC src/closed_loop.cpp src/data_variation.cpp src/delayed_policy.cpp src/steering_noise.cpp src/stop_and_go.cpp)
target_include_directories(svr_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_eval PUBLIC svr_policy_core svr_scenario svr_sim svr_world svr_vehicle)
target_compile_options(svr_eval PRIVATE ${SVR_WARNING_FLAGS})

if(TARGET svr_colocation_core AND TARGET svr_virtual_world_core)
  add_library(svr_eval_colocation STATIC src/colocation_evaluation.cpp)
  target_link_libraries(svr_eval_colocation PUBLIC svr_eval svr_colocation_core PRIVATE svr_virtual_world_core)
  target_compile_options(svr_eval_colocation PRIVATE ${SVR_WARNING_FLAGS})
endif()

if(TARGET svr_synthesis_core AND TARGET svr_virtual_world_core)
  add_library(svr_eval_camera STATIC src/camera_pipeline.cpp src/dataset_builder.cpp src/dataset_manifest.cpp)
  target_link_libraries(svr_eval_camera PUBLIC svr_eval svr_synthesis_core opencv_core
                        PRIVATE svr_virtual_world_core svr_dataset opencv_imgproc yaml-cpp)
  target_compile_options(svr_eval_camera PRIVATE ${SVR_WARNING_FLAGS})
  add_library(svr_eval_bag STATIC src/bag_datasets.cpp)
  target_link_libraries(svr_eval_bag PUBLIC svr_eval_camera svr_dataset
                        PRIVATE svr_bag svr_dds svr_msgs svr_idl opencv_imgproc yaml-cpp)
  target_compile_options(svr_eval_bag PRIVATE ${SVR_WARNING_FLAGS})
  add_library(svr_eval_policy STATIC src/policy_evaluation.cpp)
  target_link_libraries(svr_eval_policy PUBLIC svr_eval_camera PRIVATE svr_world)
  target_compile_options(svr_eval_policy PRIVATE ${SVR_WARNING_FLAGS})
endif()
