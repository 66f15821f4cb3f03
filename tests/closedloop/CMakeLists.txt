gg_add_test(test_sim_runs closedloop SOURCES test_sim_runs.cpp run_helpers.cpp LIBS gg_sim nlohmann_json::nlohmann_json)
