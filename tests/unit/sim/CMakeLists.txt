gg_add_test(test_sim unit SOURCES test_window_metrics.cpp test_run_log.cpp
  LIBS gg_sim gg_scenario gg_model gg_test_support)
