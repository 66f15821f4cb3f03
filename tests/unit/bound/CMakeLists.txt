gg_add_test(test_bound unit SOURCES test_sliding_supremum.cpp test_identification.cpp
  LIBS gg_bound)
