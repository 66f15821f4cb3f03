add_executable(gustguard-bound main.cpp bound_service.cpp)
target_link_libraries(gustguard-bound PRIVATE gg_dds gg_scheme)
