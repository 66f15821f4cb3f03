# The NMPC: tightened bounds, the NLP and its Ipopt solver (no DDS).
add_library(gg_nmpc src/plan.cpp src/tightened_bounds.cpp src/ocp.cpp src/condensed_ocp.cpp
            src/solver.cpp src/ipopt_options.cpp src/warm_start.cpp src/solution.cpp
            src/derivative_check.cpp src/disturbance.cpp src/ipopt_clock.cpp
            src/gust_preview.cpp)
target_include_directories(gg_nmpc PUBLIC include)
target_link_libraries(gg_nmpc PUBLIC Eigen3::Eigen gg_model PRIVATE gg_bound PkgConfig::IPOPT)
