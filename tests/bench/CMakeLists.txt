add_executable(gustguard-bench-nmpc bench_nmpc.cpp disturbance_laws.cpp)
target_link_libraries(gustguard-bench-nmpc PRIVATE gg_nmpc gg_indi gg_scenario gg_model CLI11::CLI11
                      nlohmann_json::nlohmann_json)
set_target_properties(gustguard-bench-nmpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)

# Fast DDS's deadline timers against the services' own count (docs/architecture.md, "QoS").
add_executable(gustguard-probe-deadline probe_deadline.cpp)
target_link_libraries(gustguard-probe-deadline PRIVATE gg_dds CLI11::CLI11)
target_compile_definitions(gustguard-probe-deadline PRIVATE GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(gustguard-probe-deadline PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)

# DDS round trips between two namespaces, through gustguard-linkem (docs/latency.md).
add_executable(gustguard-probe-rtt probe_rtt.cpp)
target_link_libraries(gustguard-probe-rtt PRIVATE gg_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(gustguard-probe-rtt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The measurements behind docs/indi.md (filter default, sensor noise): prints tables, asserts
# nothing, so it is a study and not a test.
add_executable(indi_filter_study indi_filter_study.cpp)
target_link_libraries(indi_filter_study PRIVATE gg_indi gg_bound gg_scheme gg_sim gg_scenario)
set_target_properties(indi_filter_study PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The degraded law when the NMPC worker is lost (docs/indi.md, "Degraded mode").
add_executable(gustguard-study-degraded degraded_study.cpp)
target_link_libraries(gustguard-study-degraded PRIVATE gg_sim gg_scheme gg_scenario CLI11::CLI11)
set_target_properties(gustguard-study-degraded PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${CMAKE_BINARY_DIR}/bin)
