# The security tier (docs/security.md): a rogue participant on a run's domain, with and without
# DDS Security. gustguard-rogue is the attacker; the tests run it beside deploy/launch.sh.
add_executable(gustguard-rogue rogue.cpp rogue_payloads.cpp)
target_link_libraries(gustguard-rogue PRIVATE gg_dds nlohmann_json::nlohmann_json)
set_target_properties(gustguard-rogue PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# What one protected message costs in OpenSSL, as Fast DDS 2.9.1's crypto plugin does it
# (tests/security/bench_crypto.sh).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_executable(gustguard-bench-session-key bench_session_key.cpp)
target_link_libraries(gustguard-bench-session-key PRIVATE OpenSSL::Crypto)
set_target_properties(gustguard-bench-session-key PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

gg_add_test(test_security security SOURCES test_security.cpp LIBS gg_system_support TIMEOUT 300)
add_dependencies(test_security gustguard-rogue gustguard-sim gustguard-plant gustguard-logger
                 gustguard-indi gustguard-nmpc gustguard-bound gustguard-gustsensor)
# One bundle of credentials per host (make-certs.sh --host).
gg_add_test(test_host_bundles security SOURCES test_host_bundles.cpp LIBS gg_system_support
            TIMEOUT 300)
add_dependencies(test_host_bundles gustguard-rogue gustguard-sim gustguard-plant gustguard-logger
                 gustguard-indi gustguard-nmpc gustguard-bound)
# system.MultiHost's secure case runs the rogue in a namespace of its own.
add_dependencies(test_multihost gustguard-rogue)
