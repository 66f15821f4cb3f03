add_executable(gustguard-sim main.cpp)
target_link_libraries(gustguard-sim PRIVATE gg_sim spdlog::spdlog CLI11::CLI11)
