# placeholder until the indi library lands
add_library(gg_indi INTERFACE)
target_include_directories(gg_indi INTERFACE include)
