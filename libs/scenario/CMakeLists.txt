add_library(gg_scenario src/scenario.cpp src/keys.cpp src/schemes.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_include_directories(gg_scenario PUBLIC include)
target_link_libraries(gg_scenario PUBLIC gg_model gg_config nlohmann_json::nlohmann_json)
