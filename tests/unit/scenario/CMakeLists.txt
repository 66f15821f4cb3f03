# libs/scenario: the keys, their rules, and the refusals of bad files naming file, key and line.
gg_add_test(test_scenario unit
  SOURCES test_bad_input_files.cpp test_preview_validation.cpp test_scenario_keys.cpp
  LIBS gg_scenario gg_test_support)
