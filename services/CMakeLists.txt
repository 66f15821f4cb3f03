# gustguard-sim: the in-process runner (no DDS), the reference the distributed run must match.
add_subdirectory(sim)
# The link emulator for the worker "on another host" (no DDS).
add_subdirectory(linkem)

# The distributed system (architecture.md): five services over Fast DDS and a monitor.
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(SQLite3 REQUIRED)
add_subdirectory(common)
add_subdirectory(plant)
add_subdirectory(logger)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/top/CMakeLists.txt)
  add_subdirectory(top)
endif()
# The controller services need the stages of libs/scheme; until those land, they are not built.
foreach(svc indi nmpc bound)
  if(EXISTS ${CMAKE_SOURCE_DIR}/libs/scheme/src/${svc}_stage.cpp AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${svc})
    add_subdirectory(${svc})
  else()
    message(STATUS "gustguard-${svc}: libs/scheme/src/${svc}_stage.cpp not there yet, not built")
  endif()
endforeach()
