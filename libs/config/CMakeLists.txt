add_library(gg_config src/reader.cpp src/data_dir.cpp)
target_include_directories(gg_config PUBLIC include)
target_link_libraries(gg_config PUBLIC yaml-cpp)
