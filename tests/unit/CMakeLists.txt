gg_add_test(test_model unit SOURCES test_model.cpp test_gust.cpp test_rk4.cpp test_gust_sensor.cpp
  LIBS gg_model)
gg_add_test(test_config unit SOURCES test_validation.cpp test_preview_validation.cpp
  test_scenario_keys.cpp
  LIBS gg_scenario)
add_subdirectory(nmpc)
add_subdirectory(indi)
add_subdirectory(bound)
add_subdirectory(dds)
add_subdirectory(scheme)
add_subdirectory(linkem)
add_subdirectory(sim)
