gg_add_test(test_bound unit SOURCES test_sliding_supremum.cpp test_identification.cpp
  test_bound_stage.cpp LIBS gg_bound gg_scheme gg_scenario)
