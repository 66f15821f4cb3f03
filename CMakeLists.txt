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
option(GUSTGUARD_WERROR "Treat compiler warnings as errors" OFF)
set(GUSTGUARD_SANITIZE "" CACHE STRING
    "Sanitizers to build with: address,undefined (ASan+UBSan), thread (TSan), or empty")
set_property(CACHE GUSTGUARD_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")
option(GUSTGUARD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only, ASan+UBSan)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(GUSTGUARD_WERROR)
  add_compile_options(-Werror)
endif()
# Fuzz builds (docs/security.md, "Fuzzing"; tests/fuzz/ci.sh): libFuzzer's coverage in every
# target, ASan and UBSan unless another sanitizer is asked for.
if(GUSTGUARD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GUSTGUARD_FUZZ needs clang (libFuzzer is clang's): "
                        "-DCMAKE_CXX_COMPILER=clang++-14 in a build tree of its own")
  endif()
  if(NOT GUSTGUARD_SANITIZE)
    set(GUSTGUARD_SANITIZE address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# Sanitizer builds (docs/architecture.md, "Sanitizer builds"): every target of the project, not
# the Debian libraries it links (Fast DDS, Ipopt), which cmake/sanitizer_defaults.cpp accounts for.
if(GUSTGUARD_SANITIZE)
  if(GUSTGUARD_SANITIZE STREQUAL "address,undefined" OR GUSTGUARD_SANITIZE STREQUAL "thread")
    # A report ends the process (exit code of the sanitizer), so a test cannot pass over one.
    # Line tables only (-g1, clang's -gline-tables-only): a report names file and line, and the
    # tree compiles in about two thirds of the time full debug information takes.
    add_compile_options(-fsanitize=${GUSTGUARD_SANITIZE} -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      add_compile_options(-gline-tables-only)
    else()
      add_compile_options(-g1)
    endif()
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 under -fsanitize=address warns "may be used uninitialized" inside libstdc++'s
      # <regex> (std::function moved in _NFA::_M_insert_subexpr_*): not our code, and the
      # normal build keeps the warning.
      add_compile_options(-Wno-maybe-uninitialized)
    endif()
    add_link_options(-fsanitize=${GUSTGUARD_SANITIZE})
  else()
    message(FATAL_ERROR "GUSTGUARD_SANITIZE='${GUSTGUARD_SANITIZE}': expected address,undefined, "
                        "thread or empty")
  endif()
endif()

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

# Sanitizer builds: every executable gets the runtime options and library suppressions
# (cmake/sanitizer_defaults.cpp), whoever starts it.
if(GUSTGUARD_SANITIZE)
  add_library(gg_sanitizer_defaults OBJECT cmake/sanitizer_defaults.cpp)
  link_libraries(gg_sanitizer_defaults)
endif()

add_subdirectory(libs)
add_subdirectory(idl)
add_subdirectory(services)
# Install rules, the build tree's share/gustguard and the Debian package (cmake/install.cmake).
include(cmake/install.cmake)
if(GUSTGUARD_BUILD_TESTS OR GUSTGUARD_FUZZ)
  enable_testing()
endif()
if(GUSTGUARD_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(GUSTGUARD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
