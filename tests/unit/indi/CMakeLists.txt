# test_indi_loop closes the loop through the scheme's indi stage: gg_scheme.
gg_add_test(test_indi unit
  SOURCES test_sensor_filter.cpp test_estimator.cpp test_command_law.cpp test_indi_loop.cpp
          test_model_correction.cpp
  LIBS gg_indi gg_scheme gg_scenario gg_test_support)
