add_library(gg_study src/prescient.cpp src/pool.cpp src/suite.cpp)
target_include_directories(gg_study PUBLIC include)
target_link_libraries(gg_study PUBLIC gg_sim gg_scheme gg_bound gg_model PkgConfig::IPOPT
                      nlohmann_json::nlohmann_json)
target_compile_definitions(gg_study PRIVATE GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
