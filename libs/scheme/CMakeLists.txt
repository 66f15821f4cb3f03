add_library(gg_scheme
  src/registry.cpp src/run_summary.cpp src/staged_scheme.cpp
  src/nmpc_stage.cpp src/indi_stage.cpp src/bound_stage.cpp
  src/plan_holder.cpp src/command_hold.cpp src/tick_record.cpp src/degraded_law.cpp
  src/latency_compensator.cpp src/sample_gate.cpp src/run_key.cpp src/clock_offset_hops.cpp)
target_include_directories(gg_scheme PUBLIC include)
target_link_libraries(gg_scheme PUBLIC gg_scenario gg_model gg_nmpc gg_indi gg_bound
                      nlohmann_json::nlohmann_json)
