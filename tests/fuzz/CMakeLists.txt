# libFuzzer targets (docs/security.md, "Fuzzing"): one per topic type over decoding, the field
# table, validation and conversion, one over the status types, and one each over the scenario
# loader, the parameter loader and the QoS profile loading. Built only with GUSTGUARD_FUZZ=ON and
# clang (libFuzzer is clang's), with ASan + UBSan (GUSTGUARD_SANITIZE, set by GUSTGUARD_FUZZ);
# tests/fuzz/ci.sh makes such a build tree beside the normal one and runs the `fuzz` label.
set(GG_FUZZ_RUNS 20000 CACHE STRING "Inputs per fuzz target in a CTest run (label fuzz)")
set(GG_FUZZ_SECONDS 20 CACHE STRING "Seconds at most per fuzz target in a CTest run")

# Only the sources the targets exercise, not gg_dds (which pulls in every stage and Ipopt).
add_library(gg_fuzz_support STATIC
  fuzz_support.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/participant/participant.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/participant/guarded_type.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/participant/sample_filter.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/participant/threads.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/io/convert.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/admission/envelope.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/admission/validation.cpp
  ${CMAKE_SOURCE_DIR}/services/dds/src/run/node.cpp
  ${CMAKE_SOURCE_DIR}/libs/scheme/src/run_key.cpp)
target_include_directories(gg_fuzz_support PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/services/dds/include
  ${CMAKE_SOURCE_DIR}/libs/scheme/include ${CMAKE_SOURCE_DIR}/libs/nmpc/include)
target_compile_definitions(gg_fuzz_support PUBLIC GUSTGUARD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(gg_fuzz_support PUBLIC gg_topics gg_scenario gg_model gg_config
                      spdlog::spdlog)

add_custom_target(gg_fuzzers)
# gg_add_fuzzer(NAME SUITE SOURCE [TYPE T] SEEDS dirs...): the executable build-fuzz/bin/fuzz_<name>
# (compiled with GG_FUZZ_TYPE=T if given) and the CTest case fuzz.<suite>.<name>: GG_FUZZ_RUNS
# inputs (GG_FUZZ_SECONDS at most) starting from the seed corpora, which are only read; what the
# run finds goes to build-fuzz/corpus/<name>.
function(gg_add_fuzzer name suite source)
  cmake_parse_arguments(ARG "" "TYPE" "SEEDS" ${ARGN})
  add_executable(fuzz_${name} ${source})
  target_link_libraries(fuzz_${name} PRIVATE gg_fuzz_support)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  if(ARG_TYPE)
    target_compile_definitions(fuzz_${name} PRIVATE GG_FUZZ_TYPE=${ARG_TYPE})
  endif()
  add_dependencies(gg_fuzzers fuzz_${name})
  set(work ${CMAKE_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${work})
  add_test(NAME fuzz.${suite}.${name}
           COMMAND $<TARGET_FILE:fuzz_${name}> -runs=${GG_FUZZ_RUNS}
                   -max_total_time=${GG_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${work} ${ARG_SEEDS})
  set_tests_properties(fuzz.${suite}.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
foreach(t State Truth Plan Command Residue Bound Estimate)
  string(TOLOWER ${t} n)
  gg_add_fuzzer(${n} Samples fuzz_sample.cpp TYPE ${t} SEEDS ${seeds}/${n})
endforeach()
gg_add_fuzzer(gust_report Samples fuzz_sample.cpp TYPE GustReport SEEDS ${seeds}/gust_report)
gg_add_fuzzer(status Samples fuzz_status.cpp SEEDS ${seeds}/status)
gg_add_fuzzer(scenario Loaders fuzz_scenario.cpp SEEDS ${CMAKE_SOURCE_DIR}/deploy/scenarios)
gg_add_fuzzer(params Loaders fuzz_params.cpp SEEDS ${CMAKE_SOURCE_DIR}/deploy/params)
gg_add_fuzzer(qos Loaders fuzz_qos.cpp SEEDS ${CMAKE_SOURCE_DIR}/deploy/qos)

# Writes the sample seeds (tests/fuzz/corpus/<type>/) from a run's log.db (make_seeds.cpp).
find_package(SQLite3 REQUIRED)
add_executable(gustguard-fuzz-seeds make_seeds.cpp)
target_link_libraries(gustguard-fuzz-seeds PRIVATE gg_fuzz_support SQLite::SQLite3)
