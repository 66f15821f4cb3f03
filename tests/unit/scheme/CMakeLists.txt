# libs/scheme: the tick's rules, its stages (nmpc, indi, bound) and the schemes made of them.
gg_add_test(test_scheme unit
  SOURCES test_tick_rules.cpp test_disturbance_aware.cpp test_degraded_law.cpp
    test_latency_compensator.cpp test_sample_gate.cpp test_run_key.cpp test_preview_scheme.cpp
    test_clock_offset.cpp test_bound_stage.cpp test_indi_stage.cpp test_nmpc_stage.cpp
  LIBS gg_scheme gg_sim gg_scenario gg_model gg_test_support)
