# The bound on the pitch residue (paper eq. 15, 16, 21; docs/indi.md "The bound (`libs/bound`)"):
# the online sliding-window supremum, the offline supremum over a run, the offline identification of
# wbar from predicted-versus-real pitch deviations, and eq. 21's deviation bound. No DDS.
add_library(gg_bound src/sliding_supremum.cpp src/identification.cpp)
target_include_directories(gg_bound PUBLIC include)
