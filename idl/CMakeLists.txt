# gg_topics: the topic types, generated from gustguard_topics.idl into the build tree at build
# time, by fastddsgen (the C++ types and their TopicDataTypes) and by cmake/idl_fields.py (the
# field tables of services/dds/include/gustguard/dds/io/fields.hpp).
find_package(fastcdr REQUIRED)
find_package(fastrtps 2.9 REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
set(GG_IDL ${CMAKE_CURRENT_SOURCE_DIR}/gustguard_topics.idl)
set(GG_IDL_OUT ${CMAKE_BINARY_DIR}/generated/idl)
set(GG_IDL_SOURCES ${GG_IDL_OUT}/gustguard_topics.cxx ${GG_IDL_OUT}/gustguard_topicsPubSubTypes.cxx)
set(GG_IDL_HEADERS ${GG_IDL_OUT}/gustguard_topics.h ${GG_IDL_OUT}/gustguard_topicsPubSubTypes.h)
set(GG_IDL_FIELDS ${GG_IDL_OUT}/gustguard_topics_fields.hpp)
add_custom_command(
  OUTPUT ${GG_IDL_SOURCES} ${GG_IDL_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GG_IDL_OUT}
  COMMAND fastddsgen -replace -d ${GG_IDL_OUT} ${GG_IDL}
  DEPENDS ${GG_IDL}
  WORKING_DIRECTORY ${GG_IDL_OUT}/..
  COMMENT "fastddsgen idl/gustguard_topics.idl"
  VERBATIM)
add_custom_command(
  OUTPUT ${GG_IDL_FIELDS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GG_IDL_OUT}
  COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/cmake/idl_fields.py ${GG_IDL} ${GG_IDL_FIELDS}
  DEPENDS ${GG_IDL} ${CMAKE_SOURCE_DIR}/cmake/idl_fields.py ${CMAKE_SOURCE_DIR}/cmake/idl_parse.py
  COMMENT "idl_fields.py idl/gustguard_topics.idl"
  VERBATIM)
add_library(gg_topics STATIC ${GG_IDL_SOURCES} ${GG_IDL_HEADERS} ${GG_IDL_FIELDS})
# Generated code is not ours to make warning-clean.
set_source_files_properties(${GG_IDL_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(gg_topics PUBLIC ${GG_IDL_OUT})
target_link_libraries(gg_topics PUBLIC fastcdr fastrtps)
