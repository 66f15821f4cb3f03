# The link emulator's decisions (delay with jitter, loss, cuts, release order) and the netem
# backend's tc command lines: what services/linkem carries out on real packets. No netfilter,
# no DDS.
add_library(gg_linkem src/link_model.cpp src/netem.cpp)
target_include_directories(gg_linkem PUBLIC include)
