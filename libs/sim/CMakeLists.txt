add_library(gg_sim src/plant.cpp src/run.cpp src/run_log.cpp src/window_metrics.cpp)
target_include_directories(gg_sim PUBLIC include PRIVATE ${GUSTGUARD_GENERATED_DIR})
target_link_libraries(gg_sim PUBLIC gg_scheme gg_scenario gg_model nlohmann_json::nlohmann_json)
add_dependencies(gg_sim gg_version)
