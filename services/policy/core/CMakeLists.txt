# svr_policy_core: the Policy interface and factory, the privileged ExpertDriver (pure pursuit +
# IDM on a scenario::Route), the blind CruiseDriver baseline, and the joystick/wheel teleop
# mapping and js_event reader. No DDS: the policy node fills PolicyInput from topics.
add_library(svr_policy_core STATIC
  src/expert_driver.cpp
  src/policy.cpp
  src/teleop.cpp
)
add_library(svr::policy_core ALIAS svr_policy_core)
target_include_directories(svr_policy_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svr_policy_core PUBLIC svr_scenario svr_vehicle svr_world)
target_compile_options(svr_policy_core PRIVATE ${SVR_WARNING_FLAGS})
