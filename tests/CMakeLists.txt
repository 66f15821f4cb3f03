find_package(GTest REQUIRED)
include(GoogleTest)

# gg_add_test(NAME TIER SOURCES... LIBS libs...): one GoogleTest executable whose cases are
# registered with CTest as "<tier>.<Suite>.<Case>" and labelled with the tier, so that
# `ctest -L unit` or `ctest -R '^closedloop\.'` picks a tier.
# SERIAL: each case runs alone (realtime runs: the CPUs are theirs); SERIAL_EXCEPT F: the cases
# the gtest filter F matches (lockstep runs, which wait rather than miss) run beside other tests.
# LOCK R: no two cases holding resource R run at once (netns: a NetnsPair reaps its prefix's
# namespaces).
function(gg_add_test name tier)
  cmake_parse_arguments(ARG "SERIAL" "TIMEOUT;SERIAL_EXCEPT;LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             GUSTGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(props LABELS ${tier} TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LOCK)
    list(APPEND props RESOURCE_LOCK ${ARG_LOCK})
  endif()
  if(ARG_SERIAL_EXCEPT)
    gtest_discover_tests(${name} TEST_PREFIX "${tier}." DISCOVERY_TIMEOUT 60
                         TEST_FILTER "-${ARG_SERIAL_EXCEPT}" PROPERTIES ${props} RUN_SERIAL TRUE)
    gtest_discover_tests(${name} TEST_PREFIX "${tier}." DISCOVERY_TIMEOUT 60
                         TEST_FILTER "${ARG_SERIAL_EXCEPT}" PROPERTIES ${props})
    return()
  endif()
  if(ARG_SERIAL)
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${tier}." DISCOVERY_TIMEOUT 60
                       PROPERTIES ${props})
endfunction()

add_subdirectory(unit)
add_subdirectory(closedloop)
add_subdirectory(system)
add_subdirectory(bench)
add_subdirectory(security)
add_subdirectory(soak)
add_subdirectory(load)
add_subdirectory(view)
add_subdirectory(install)
