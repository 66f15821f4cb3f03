add_executable(gustguard-gustsensor main.cpp gustsensor_service.cpp)
target_link_libraries(gustguard-gustsensor PRIVATE gg_dds gg_scheme)
