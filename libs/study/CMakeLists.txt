add_library(gg_study src/prescient.cpp src/pool.cpp src/runner.cpp src/rows.cpp src/published.cpp
            src/report.cpp src/paper_suite.cpp src/authority_suite.cpp src/gustmap_suite.cpp
            src/bounds_suite.cpp src/robustness_suite.cpp
            src/flowspeed_suite.cpp src/preview_suite.cpp)
target_include_directories(gg_study PUBLIC include)
target_link_libraries(gg_study PUBLIC gg_sim gg_scheme gg_bound gg_model gg_config PkgConfig::IPOPT
                      nlohmann_json::nlohmann_json)
