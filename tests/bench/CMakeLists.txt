add_executable(gustguard-bench-nmpc bench_nmpc.cpp)
target_link_libraries(gustguard-bench-nmpc PRIVATE gg_nmpc gg_scenario gg_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
set_target_properties(gustguard-bench-nmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)
