# placeholder until the bound library lands
add_library(gg_bound INTERFACE)
target_include_directories(gg_bound INTERFACE include)
