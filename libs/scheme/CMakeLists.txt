add_library(gg_scheme src/registry.cpp)
target_include_directories(gg_scheme PUBLIC include)
target_link_libraries(gg_scheme PUBLIC gg_scenario gg_model)
