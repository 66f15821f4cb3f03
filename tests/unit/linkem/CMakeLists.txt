gg_add_test(test_link_model unit SOURCES test_link_model.cpp LIBS gg_linkem)
