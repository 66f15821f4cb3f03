# The load tier (label `load`; docs/benchmarks.md, "Under load"): the realtime headline (5 s)
# beside two busy loops at normal priority, beside a foreign participant (no run key, in the run's
# partition) writing Commands at 100 kHz, or States at 100 kHz, and beside a stranger (outside
# the partition) writing both at 100 kHz. Each must keep every row and every state seq and exit 0
# (tests/load/load_case.sh; its `flood`, `both`, `memory` and `slowdisk` cases are for hand
# runs: their figures in docs/benchmarks.md). Plan deadline misses: the target is 0, measured 0-9
# here on a shared 2-CPU host (docs/benchmarks.md, "Under load"); the cases fail beyond 20.
# Loopback only; a domain of 170..179.
# load_case NAME CASE: the CTest case load.Headline.NAME, load_case.sh CASE.
function(load_case name case_)
  add_test(NAME load.Headline.${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/load_case.sh ${case_} ${CMAKE_BINARY_DIR}/load/${case_}
                   ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(load.Headline.${name} PROPERTIES LABELS load TIMEOUT 150 RUN_SERIAL TRUE
                       ENVIRONMENT LOAD_MAX_PLAN_MISSES=20)
endfunction()
load_case(TwoCpuHogsKeepTheWholeRecord hogs)
load_case(ForeignCommandsAt100kHzKeepTheWholeRecord commands)
load_case(ForeignStatesAt100kHzKeepTheWholeRecord states)
load_case(AStrangersFloodNeverReachesTheRun stranger)

# A disk that writes slowly (load_case.sh slowdisk; not a CTest case: docs/benchmarks.md).
add_library(gustguard-slow-disk MODULE slow_disk.cpp)
set_target_properties(gustguard-slow-disk PROPERTIES PREFIX "" OUTPUT_NAME gustguard-slow-disk
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(gustguard-slow-disk PRIVATE ${CMAKE_DL_LIBS})
