# The topic types, generated at build time with fastddsgen (never committed). With DDS: also their DDS
# type support and type objects (-typeobject). Without (SATSIM_WITH_DDS=OFF): the types alone, which need
# only Fast CDR (and the header-only fixed_size_string.hpp fastddsgen's bounded strings are declared in).
set(IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/satsim.idl)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
if(SATSIM_WITH_DDS)
  set(GEN_SOURCES ${GEN_DIR}/satsim.cxx ${GEN_DIR}/satsimPubSubTypes.cxx ${GEN_DIR}/satsimTypeObject.cxx)
  set(GEN_HEADERS ${GEN_DIR}/satsim.h ${GEN_DIR}/satsimPubSubTypes.h ${GEN_DIR}/satsimTypeObject.h)
  add_custom_command(
    OUTPUT ${GEN_SOURCES} ${GEN_HEADERS}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
    COMMAND ${FASTDDSGEN} -replace -typeobject -d ${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${IDL_FILE}
    COMMAND ${CMAKE_COMMAND} -DFILE=${GEN_DIR}/satsimTypeObject.cxx -DIDL=satsim -P ${CMAKE_CURRENT_SOURCE_DIR}/register_once.cmake
    DEPENDS ${IDL_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/register_once.cmake
    COMMENT "fastddsgen: generating the satsim topic types"
    VERBATIM)
  add_library(satsim_idl SHARED ${GEN_SOURCES})
  target_link_libraries(satsim_idl PUBLIC fastcdr fastrtps)
else()
  set(GEN_SOURCES ${GEN_DIR}/satsim.cxx)
  add_custom_command(
    OUTPUT ${GEN_SOURCES} ${GEN_DIR}/satsim.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
    COMMAND ${FASTDDSGEN} -replace -d ${GEN_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR} ${IDL_FILE}
    DEPENDS ${IDL_FILE}
    COMMENT "fastddsgen: generating the satsim topic types (no DDS type support)"
    VERBATIM)
  add_library(satsim_idl SHARED ${GEN_SOURCES})
  target_link_libraries(satsim_idl PUBLIC fastcdr)
endif()
target_include_directories(satsim_idl PUBLIC ${GEN_DIR})
target_compile_options(satsim_idl PRIVATE -w)
