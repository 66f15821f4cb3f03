add_executable(gustguard-plant main.cpp plant_service.cpp)
target_link_libraries(gustguard-plant PRIVATE gg_dds gg_sim)
