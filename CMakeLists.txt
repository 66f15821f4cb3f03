cmake_minimum_required(VERSION 3.25)
project(gustguard VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(GUSTGUARD_BUILD_TESTS "Build the tests and benchmarks" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# The project's version as git describes it, regenerated at every build.
set(GUSTGUARD_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${GUSTGUARD_GENERATED_DIR}/gustguard)
add_custom_target(gg_version ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR}
          -DOUT=${GUSTGUARD_GENERATED_DIR}/gustguard/version.hpp -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${GUSTGUARD_GENERATED_DIR}/gustguard/version.hpp
  COMMENT "git describe")

add_subdirectory(libs)
add_subdirectory(services)
if(GUSTGUARD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
