# System tests: the distributed services over loopback DDS, against the in-process runner. Each
# test case takes a domain of its own (system_helpers.hpp) and stops what it starts. The
# executables they run must be built: they depend on them.
find_package(SQLite3 REQUIRED)
set(gg_system_targets gustguard-sim gustguard-plant gustguard-logger gustguard-indi gustguard-nmpc
    gustguard-bound gustguard-top gustguard-linkem gustguard-gustsensor)

# What the system, security, install and view tests share (domains, directories, processes,
# trajectories, namespaces): compiled once and linked by each test executable, not once per
# executable that uses it (15 of them, in each build tree).
add_library(gg_system_support STATIC system_helpers.cpp trajectory_check.cpp netns.cpp)
target_include_directories(gg_system_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(gg_system_support PUBLIC GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                    GUSTGUARD_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(gg_system_support PUBLIC GTest::gtest nlohmann_json::nlohmann_json)

gg_add_test(test_distributed system SOURCES test_distributed.cpp
            LIBS gg_system_support SQLite::SQLite3 TIMEOUT 600)
gg_add_test(test_realtime system SOURCES test_realtime.cpp LIBS gg_system_support SERIAL TIMEOUT 600)
gg_add_test(test_samples system SOURCES test_samples.cpp test_endpoints.cpp
            LIBS gg_dds gg_dds_testing gg_system_support TIMEOUT 300)
# The participant profiles of deploy/qos/loopback.xml (no process started).
gg_add_test(test_qos system SOURCES test_qos.cpp LIBS gg_dds gg_system_support TIMEOUT 120)
# Bad scenarios, QoS files and launch.sh options: refused with exit code 2, nothing started.
gg_add_test(test_bad_input system SOURCES test_bad_input.cpp LIBS gg_system_support TIMEOUT 300)
add_dependencies(test_bad_input ${gg_system_targets})
# trace_report.py on a made-up trace (Python 3 only; no DDS).
gg_add_test(test_trace_report system SOURCES test_trace_report.cpp LIBS gg_system_support TIMEOUT 120)
# Two network namespaces (root; skipped otherwise): the worker in one, the rest in the other.
gg_add_test(test_multihost system SOURCES test_multihost.cpp LIBS gg_system_support LOCK netns
            TIMEOUT 600)
# Link faults (tier and label `fault`): gustguard-linkem on the veth between two namespaces, with
# UDP datagrams and with a realtime run whose worker is across the link (root; skipped otherwise).
gg_add_test(test_linkem fault SOURCES test_linkem.cpp test_link_faults.cpp
            LIBS gg_system_support SERIAL SERIAL_EXCEPT "LinkEm.*" LOCK netns TIMEOUT 300)
# Supervision (tier and label `fault`): launch.sh with a service killed, stalled or restarted
# mid-run, and launch.sh itself killed.
gg_add_test(test_supervision fault SOURCES test_supervision.cpp LIBS gg_system_support SERIAL
            SERIAL_EXCEPT "*Lockstep*" TIMEOUT 300)
add_dependencies(test_supervision ${gg_system_targets})
add_dependencies(test_distributed ${gg_system_targets})
add_dependencies(test_realtime ${gg_system_targets})
add_dependencies(test_samples ${gg_system_targets})
add_dependencies(test_multihost ${gg_system_targets})
add_dependencies(test_linkem ${gg_system_targets})
