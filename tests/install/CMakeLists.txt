# The install rules (cmake/install.cmake): a prefix installed, moved and run with the checkout
# hidden (root: a mount namespace). Tier `system`, labels `system` and `install`.
add_executable(test_install test_install.cpp)
target_link_libraries(test_install PRIVATE GTest::gtest_main gg_system_support)
set_target_properties(test_install PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(test_install ${GUSTGUARD_PROGRAMS})
gtest_discover_tests(test_install TEST_PREFIX "system." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "system;install" TIMEOUT 300)

# The run file of a run across hosts: two launchers on loopback, one given only the file.
add_executable(test_run_file test_run_file.cpp)
target_link_libraries(test_run_file PRIVATE GTest::gtest_main gg_system_support)
set_target_properties(test_run_file PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(test_run_file ${GUSTGUARD_PROGRAMS})
gtest_discover_tests(test_run_file TEST_PREFIX "system." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "system" TIMEOUT 300)

# Two hosts from the package (deploy/experiments/two-hosts.sh; root, skipped otherwise): the
# fixture builds the .deb of this tree once (deploy/package.sh, no lintian), both cases unpack it.
# Without root the cases skip, and so does the package (exit 77).
add_test(NAME system.TwoHosts.Package
         COMMAND /bin/sh -c "[ \"$(id -u)\" = 0 ] || { echo 'needs root, as the cases: no package'; exit 77; }; exec \"$0\" --no-lintian --out \"$1\""
                 ${CMAKE_SOURCE_DIR}/deploy/package.sh ${CMAKE_BINARY_DIR}/tests/two-hosts-package)
set_tests_properties(system.TwoHosts.Package PROPERTIES LABELS "system;install" TIMEOUT 300
                     ENVIRONMENT "GUSTGUARD_BUILD_DIR=${CMAKE_BINARY_DIR}" SKIP_RETURN_CODE 77
                     FIXTURES_SETUP gg_two_hosts_package)
add_executable(test_two_hosts test_two_hosts.cpp)
target_link_libraries(test_two_hosts PRIVATE GTest::gtest_main gg_system_support)
set_target_properties(test_two_hosts PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(test_two_hosts ${GUSTGUARD_PROGRAMS})
# One label: gtest_discover_tests splits a list value into property names. The realtime case
# runs alone; the lockstep one beside other tests, but with no other namespace test.
gtest_discover_tests(test_two_hosts TEST_PREFIX "system." DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-*Lockstep*"
                     PROPERTIES LABELS system TIMEOUT 300 RUN_SERIAL TRUE RESOURCE_LOCK netns
                     FIXTURES_REQUIRED gg_two_hosts_package)
gtest_discover_tests(test_two_hosts TEST_PREFIX "system." DISCOVERY_TIMEOUT 60
                     TEST_FILTER "*Lockstep*"
                     PROPERTIES LABELS system TIMEOUT 300 RESOURCE_LOCK netns
                     FIXTURES_REQUIRED gg_two_hosts_package)
