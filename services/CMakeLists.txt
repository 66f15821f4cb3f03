# gustguard-sim: the in-process runner (no DDS), the reference the distributed run must match.
add_subdirectory(sim)
