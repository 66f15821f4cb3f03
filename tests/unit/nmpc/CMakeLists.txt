gg_add_test(test_nmpc unit
  SOURCES test_tightened_bounds.cpp test_solver.cpp test_disturbance.cpp test_gust_preview.cpp
  LIBS gg_nmpc gg_model gg_test_support)
