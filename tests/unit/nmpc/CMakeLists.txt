gg_add_test(test_nmpc unit
  SOURCES test_tightened_bounds.cpp test_solver.cpp
  LIBS gg_nmpc gg_model)
