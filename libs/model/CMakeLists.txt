add_library(gg_model src/wing_model.cpp src/rk4.cpp src/params.cpp src/gust_sensor.cpp)
target_include_directories(gg_model PUBLIC include)
target_link_libraries(gg_model PUBLIC Eigen3::Eigen gg_config)
