add_executable(sceto-plan sceto_plan.cpp)
target_link_libraries(sceto-plan PRIVATE sceto::sceto sceto_project_options)

if(SCETO_BUILD_TESTS)
  add_test(NAME example.sceto-plan COMMAND sceto-plan)
  set_tests_properties(example.sceto-plan PROPERTIES PASS_REGULAR_EXPRESSION "ergodic metric")
endif()
