add_executable(gustguard-sim main.cpp)
target_link_libraries(gustguard-sim PRIVATE gg_sim gg_study spdlog::spdlog CLI11::CLI11)
