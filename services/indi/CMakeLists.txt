add_executable(gustguard-indi main.cpp indi_service.cpp)
target_link_libraries(gustguard-indi PRIVATE gg_dds gg_scheme)
