add_library(gg_test_helpers STATIC run_helpers.cpp)
target_link_libraries(gg_test_helpers PUBLIC nlohmann_json::nlohmann_json)
target_compile_definitions(gg_test_helpers PRIVATE GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   GUSTGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_include_directories(gg_test_helpers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
gg_add_test(test_sim_runs closedloop SOURCES test_sim_runs.cpp LIBS gg_test_helpers)
gg_add_test(test_schemes closedloop SOURCES test_schemes.cpp LIBS gg_test_helpers)
gg_add_test(test_suite closedloop SOURCES test_suite.cpp LIBS gg_test_helpers TIMEOUT 600)
# tests/unit/support: the shipped scenarios, loaded in-process as the unit tests load them.
gg_add_test(test_degraded closedloop SOURCES test_degraded.cpp
  LIBS gg_test_helpers gg_sim gg_test_support)
gg_add_test(test_preview closedloop SOURCES test_preview.cpp LIBS gg_test_helpers)
