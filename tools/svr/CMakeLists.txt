# The `svr` CLI: topics, nodes, bags, worlds, datasets, training the CIL network and its Grad-CAM. `svr world
# scenario` drives with the expert in the loop harness (eval/), so the CLI needs the policy
# service's core; `svr dataset build` its camera stage (synthesis and the virtual world's
# renderer) too.
if(NOT TARGET svr_eval)
  message(FATAL_ERROR "the svr CLI needs the loop harness (eval/), which needs 'policy' in SVR_SERVICES")
endif()
if(NOT TARGET svr_eval_camera)
  message(FATAL_ERROR "`svr dataset build` needs eval's camera stage, which needs 'synthesis' and 'virtual_world' in SVR_SERVICES")
endif()
add_executable(svr main.cpp bag_commands.cpp bag_poses.cpp cil_commands.cpp dataset_commands.cpp parameter_commands.cpp plot_commands.cpp
                   synthesis_commands.cpp topic_commands.cpp train_commands.cpp world_commands.cpp top_down_map.cpp)
target_link_libraries(svr PRIVATE svr_eval svr_eval_camera svr_eval_bag svr_metrics svr_dds svr_base svr_msgs svr_bag
                                  svr_bag_dds svr_dataset svr_sim svr_scenario svr_world svr_vehicle svr_cil CLI11::CLI11
                                  opencv_imgcodecs opencv_imgproc)
target_compile_options(svr PRIVATE ${SVR_WARNING_FLAGS})
# `svr docs parameters <service>` renders the parameter table of each service core this build has.
foreach(core gateway colocation virtual_world synthesis policy recorder)
  if(TARGET svr_${core}_core)
    string(TOUPPER "${core}" core_upper)
    target_link_libraries(svr PRIVATE svr_${core}_core)
    target_compile_definitions(svr PRIVATE SVR_HAS_${core_upper}_CORE)
  endif()
endforeach()
