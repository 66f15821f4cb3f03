# placeholder until the nmpc library lands
add_library(gg_nmpc INTERFACE)
target_include_directories(gg_nmpc INTERFACE include)
