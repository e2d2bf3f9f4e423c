# The architecture as a test: the dependency rule on this tree, and the checker on fixture
# trees that break it (docs/architecture.md, "The dependency rule").
add_test(NAME architecture.dependency_rule
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_dependency_rule.sh ${CMAKE_SOURCE_DIR})
add_test(NAME architecture.dependency_rule_checker_refuses_violations
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dependency_rule_selftest.sh ${CMAKE_CURRENT_SOURCE_DIR}/check_dependency_rule.sh)
set_tests_properties(architecture.dependency_rule architecture.dependency_rule_checker_refuses_violations
                     PROPERTIES TIMEOUT 120)
add_test(NAME architecture.layout_block COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layout_block.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(architecture.layout_block PROPERTIES TIMEOUT 60)
add_test(NAME architecture.service_readmes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_service_readmes.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(architecture.service_readmes PROPERTIES TIMEOUT 60)
