gg_add_test(test_scheme unit
  SOURCES test_tick_rules.cpp test_run_log.cpp test_disturbance_aware.cpp test_degraded_law.cpp
    test_latency_compensator.cpp test_sample_gate.cpp test_run_key.cpp test_preview_scheme.cpp
    test_clock_offset.cpp
  LIBS gg_scheme gg_sim gg_scenario gg_model)
