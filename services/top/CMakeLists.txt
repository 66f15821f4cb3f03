add_executable(gustguard-top main.cpp top_monitor.cpp)
target_link_libraries(gustguard-top PRIVATE gg_dds)
