# gustguard-sim: the in-process runner (no DDS), the reference the distributed run must match.
add_subdirectory(sim)
# The link emulator for the worker "on another host" (no DDS).
add_subdirectory(linkem)

# The distributed system (architecture.md): five services over Fast DDS and a monitor.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(SQLite3 REQUIRED)
add_subdirectory(dds)
add_subdirectory(plant)
add_subdirectory(logger)
add_subdirectory(top)
add_subdirectory(indi)
add_subdirectory(nmpc)
add_subdirectory(bound)
# The gust sensor ahead of the wing (preview_nmpc).
add_subdirectory(gustsensor)
# The run in a browser and in Foxglove (gustguard-bridge), and as MCAP (gustguard-export).
add_subdirectory(bridge)
