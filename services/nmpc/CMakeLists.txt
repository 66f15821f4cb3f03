add_executable(gustguard-nmpc main.cpp nmpc_service.cpp)
target_link_libraries(gustguard-nmpc PRIVATE gg_dds gg_scheme)
