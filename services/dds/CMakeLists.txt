# gg_dds (include prefix gustguard/dds/): the DDS plumbing every service shares. With the
# services, the only code that includes DDS headers. Its rooms, each a folder of include/ and src/,
# bottom up (each includes only those below it):
#   participant/  the participant from the XML profile, its QoS profile names, the types and the
#                 content filter it registers, where its threads run
#   io/           typed readers and writers, deadlines, the field tables, the conversions to the
#                 library's types, the controllers' journals
#   admission/    what a taken sample must pass: its writer, the run's envelope, its tick
#   run/          a service's frame and lifecycle: node and waitset, status board, the consumer
#                 services' core, consumer loop, end of run, service_main (command line, startup
#                 checks, realtime settings, signals)
# The topic types (gg_topics) are generated in idl/CMakeLists.txt.
add_library(gg_dds STATIC
  src/participant/participant.cpp src/participant/guarded_type.cpp
  src/participant/sample_filter.cpp src/participant/threads.cpp
  src/io/convert.cpp
  src/admission/envelope.cpp src/admission/validation.cpp src/admission/admission.cpp
  src/run/node.cpp src/run/status_board.cpp src/run/service_core.cpp src/run/consumer_loop.cpp
  src/run/end_of_run.cpp src/run/command_line.cpp src/run/startup_checks.cpp src/run/realtime.cpp
  src/run/signals.cpp src/run/service_main.cpp)
target_include_directories(gg_dds PUBLIC include)
target_link_libraries(gg_dds PUBLIC gg_topics gg_scheme gg_scenario gg_model spdlog::spdlog
                      CLI11::CLI11 Threads::Threads)

# testing/: a writer of arbitrary payload bytes (raw_writer.hpp), for the tests that send what no
# service would.
add_library(gg_dds_testing STATIC src/testing/raw_writer.cpp)
target_link_libraries(gg_dds_testing PUBLIC gg_dds)
