add_executable(gustguard-logger main.cpp logger_service.cpp sqlite_store.cpp db_source.cpp record_size.cpp)
target_link_libraries(gustguard-logger PRIVATE gg_dds gg_sim SQLite::SQLite3)
