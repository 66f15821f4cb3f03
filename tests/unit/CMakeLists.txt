gg_add_test(test_config unit SOURCES test_bad_input_files.cpp test_preview_validation.cpp
  test_scenario_keys.cpp
  LIBS gg_scenario)
add_subdirectory(model)
add_subdirectory(nmpc)
add_subdirectory(indi)
add_subdirectory(bound)
add_subdirectory(dds)
add_subdirectory(scheme)
add_subdirectory(linkem)
add_subdirectory(sim)
