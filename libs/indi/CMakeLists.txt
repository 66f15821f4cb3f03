# INDI (paper eq. 11-14, 22-24; docs/indi.md "Filter, estimate, command"): the sensor filter, the
# disturbance estimator, the desired deflection, the bounded command law and the residue. No DDS.
add_library(gg_indi src/sensor_filter.cpp src/disturbance_estimator.cpp src/command_law.cpp
            src/model_correction.cpp)
target_include_directories(gg_indi PUBLIC include)
target_link_libraries(gg_indi PUBLIC gg_model Eigen3::Eigen)
