# The unit tests: a folder per library of libs/ (dds: the DDS side's pure parts), each folder one
# executable. support/ holds what several of them share, headers only: the paper's wing and
# scenarios (paper_params.hpp, scenarios.hpp), a plan (plans.hpp), a test's scenario files
# (scenario_files.hpp).
add_library(gg_test_support INTERFACE)
target_include_directories(gg_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_subdirectory(model)
add_subdirectory(scenario)
add_subdirectory(nmpc)
add_subdirectory(indi)
add_subdirectory(bound)
add_subdirectory(dds)
add_subdirectory(scheme)
add_subdirectory(linkem)
add_subdirectory(sim)
