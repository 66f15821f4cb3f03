# gustguard-bridge: the run's topics over the Foxglove WebSocket protocol and the page that
# charts them; gustguard-export: log.db as MCAP with the same channels (docs/viewing.md).
find_package(OpenSSL REQUIRED)

# One sample as JSON and its schema, shared by the bridge and the exporter.
add_library(gg_topic_json STATIC topic_json.cpp)
target_include_directories(gg_topic_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gg_topic_json PUBLIC gg_dds)

add_executable(gustguard-bridge main.cpp bridge_service.cpp foxglove_server.cpp replay.cpp
               log_db_reader.cpp)
target_link_libraries(gustguard-bridge PRIVATE gg_topic_json gg_dds OpenSSL::Crypto
                      nlohmann_json::nlohmann_json SQLite::SQLite3)

add_executable(gustguard-export export_main.cpp mcap_writer.cpp log_db_reader.cpp)
target_link_libraries(gustguard-export PRIVATE gg_topic_json SQLite::SQLite3 CLI11::CLI11)

# The page: web/ and uPlot (from the npm packages deploy/view/setup.sh installs into
# <build>/view/node_modules) into <build>/share/gustguard/web, where the bridge looks beside its
# bin/ directory. Copied at every build; without the npm packages the page says uPlot is missing.
add_custom_target(gustguard-view-web ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/web
          -DNODE_MODULES=${CMAKE_BINARY_DIR}/view/node_modules
          -DDEST=${CMAKE_BINARY_DIR}/share/gustguard/web -P ${CMAKE_CURRENT_SOURCE_DIR}/copy_web.cmake
  COMMENT "the bridge's page into share/gustguard/web"
  VERBATIM)
add_dependencies(gustguard-bridge gustguard-view-web)
