# Writes the project's `git describe` into a header at build time (only when it changes), so every
# run's manifest names the code that produced it.
execute_process(
  COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE v
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT v)
  set(v "unknown")
endif()
set(content "#pragma once\n#define GUSTGUARD_VERSION \"${v}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${content}")
  file(WRITE ${OUT} "${content}")
endif()
