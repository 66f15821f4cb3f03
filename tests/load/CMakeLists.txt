# The load tier (label `load`; docs/benchmarks.md, "Under load"): the realtime headline (5 s)
# beside two busy loops at normal priority, beside a foreign participant (no run key, in the run's
# partition) writing Commands at 100 kHz, or States at 100 kHz, and beside a stranger (outside
# the partition) writing both at 100 kHz. Each must keep every row and every state seq and exit 0
# (tests/load/load_case.sh; its `flood`, `both`, `memory` and `slowdisk` cases are for hand
# runs: their figures in docs/benchmarks.md). Plan deadline misses: the target is 0, measured 0-9
# here on a shared 2-CPU host (docs/benchmarks.md, "Under load"); the cases fail beyond 20.
# Loopback only; a domain of 170..179.
add_test(NAME load.Headline.TwoCpuHogsKeepTheWholeRecord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh hogs ${CMAKE_BINARY_DIR}/load/hogs
                 ${CMAKE_BINARY_DIR}/bin)
add_test(NAME load.Headline.ForeignCommandsAt100kHzKeepTheWholeRecord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh commands ${CMAKE_BINARY_DIR}/load/commands
                 ${CMAKE_BINARY_DIR}/bin)
add_test(NAME load.Headline.ForeignStatesAt100kHzKeepTheWholeRecord
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh states ${CMAKE_BINARY_DIR}/load/states
                 ${CMAKE_BINARY_DIR}/bin)
add_test(NAME load.Headline.AStrangersFloodNeverReachesTheRun
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh stranger ${CMAKE_BINARY_DIR}/load/stranger
                 ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(load.Headline.TwoCpuHogsKeepTheWholeRecord
                     load.Headline.ForeignCommandsAt100kHzKeepTheWholeRecord
                     load.Headline.ForeignStatesAt100kHzKeepTheWholeRecord
                     load.Headline.AStrangersFloodNeverReachesTheRun
                     PROPERTIES LABELS load TIMEOUT 150 RUN_SERIAL TRUE ENVIRONMENT LOAD_MAX_PLAN_MISSES=20)

# A disk that writes slowly (load_case.sh slowdisk; not a CTest case: docs/benchmarks.md).
add_library(gustguard-slow-disk MODULE slow_disk.cpp)
set_target_properties(gustguard-slow-disk PROPERTIES PREFIX "" OUTPUT_NAME gustguard-slow-disk
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gustguard-slow-disk PRIVATE ${CMAKE_DL_LIBS})
