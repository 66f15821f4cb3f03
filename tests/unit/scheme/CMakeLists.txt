gg_add_test(test_scheme unit
<<<<<<< HEAD
  SOURCES test_tick_rules.cpp test_run_log.cpp test_disturbance_aware.cpp
=======
  SOURCES test_tick_rules.cpp test_run_log.cpp test_degraded_law.cpp
>>>>>>> 07933c2 (Degraded mode: an LQR through INDI when no usable plan arrives)
  LIBS gg_scheme gg_sim gg_scenario gg_model)
