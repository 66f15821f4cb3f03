# The view (docs/viewing.md) with real clients: @foxglove/ws-protocol's client against
# gustguard-bridge during a run, @mcap/core reading gustguard-export's MCAP file, the bridge's
# page in headless Chromium. Named system.View.*, labelled view. The npm packages
# come from deploy/view/setup.sh (run by the tests); without node, npm or the packages, or
# without Chromium for the page, a test skips and says what is missing.
find_package(SQLite3 REQUIRED)
add_executable(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE GTest::gtest_main gg_system_support SQLite::SQLite3)
set_target_properties(test_view PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(test_view gustguard-bridge gustguard-export gustguard-view-web gustguard-plant
                 gustguard-logger gustguard-indi gustguard-nmpc gustguard-bound)
gtest_discover_tests(test_view TEST_PREFIX "system." DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS view TIMEOUT 300)
