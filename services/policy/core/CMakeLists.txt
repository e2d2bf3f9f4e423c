# svr_policy_core: the Policy interface and factory, the privileged ExpertDriver (pure pursuit +
# IDM on a scenario::Route), the blind CruiseDriver baseline, and the joystick/wheel teleop
# mapping and js_event reader, and what the node keeps between messages: its config, the
# control tick's rule (fresh pose, route progress, hold), one command per instant and the
# teleop session. No DDS and no torch: the policy node fills PolicyInput from topics.
add_library(svr_policy_core STATIC
  src/control_state.cpp
  src/expert_driver.cpp
  src/policy.cpp
  src/policy_node_config.cpp
  src/policy_parameters.cpp
  src/teleop.cpp
)
add_library(svr::policy_core ALIAS svr_policy_core)
target_include_directories(svr_policy_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_policy_core PUBLIC svr_scenario svr_vehicle svr_world svr_base opencv_core)
target_compile_options(svr_policy_core PRIVATE ${SVR_WARNING_FLAGS})

# svr_policy_cil: the learned driver, CilPolicy (svr/policy/cil_policy.h) on svr_cil's
# single-thread inference. Its own library so that only what drives with it links libtorch;
# its header includes no torch.
add_library(svr_policy_cil STATIC src/cil_policy.cpp)
add_library(svr::policy_cil ALIAS svr_policy_cil)
target_link_libraries(svr_policy_cil PUBLIC svr_policy_core svr_cil opencv_core)
target_compile_options(svr_policy_cil PRIVATE ${SVR_WARNING_FLAGS})
