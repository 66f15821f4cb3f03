# The load tier (label `load`; docs/benchmarks.md, "Under load"): the realtime headline (5 s)
# beside two busy loops at normal priority, and beside a foreign participant (no run key) writing
# Commands at 100 kHz. Each must keep every row and every state seq and exit 0
# (tests/load/load_case.sh; its `flood` and `both` cases, a state flood besides, are for hand
# runs: their figures in docs/benchmarks.md). Plan deadline misses: the target is 0, measured 0-9
# here on a shared 2-CPU host (docs/benchmarks.md, "Under load"); the cases fail beyond 20.
# Loopback only; a domain of 170..179.
add_test(NAME load.Headline.TwoCpuHogsKeepTheWholeRecord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh hogs ${CMAKE_BINARY_DIR}/load/hogs
                 ${CMAKE_BINARY_DIR}/bin)
add_test(NAME load.Headline.ForeignCommandsAt100kHzKeepTheWholeRecord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh commands ${CMAKE_BINARY_DIR}/load/commands
                 ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(load.Headline.TwoCpuHogsKeepTheWholeRecord
                     load.Headline.ForeignCommandsAt100kHzKeepTheWholeRecord
                     PROPERTIES LABELS load TIMEOUT 150 RUN_SERIAL TRUE ENVIRONMENT LOAD_MAX_PLAN_MISSES=20)
