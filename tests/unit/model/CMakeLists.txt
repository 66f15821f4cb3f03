# libs/model: the wing, the gust and its sensor, the one RK4.
gg_add_test(test_model unit SOURCES test_model.cpp test_gust.cpp test_rk4.cpp test_gust_sensor.cpp
  LIBS gg_model gg_test_support)
