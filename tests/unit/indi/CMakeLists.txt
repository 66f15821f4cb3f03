gg_add_test(test_indi unit
  SOURCES test_sensor_filter.cpp test_estimator.cpp test_command_law.cpp test_indi_loop.cpp
          test_indi_stage.cpp
  LIBS gg_indi gg_scheme gg_scenario)

# The measurements behind docs/indi.md (filter default, sensor noise): prints tables, asserts
# nothing, so it is an executable and not a test.
add_executable(indi_filter_study indi_filter_study.cpp)
target_link_libraries(indi_filter_study PRIVATE gg_indi gg_bound gg_scheme gg_sim gg_scenario)
set_target_properties(indi_filter_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
