# The layering rule (docs/layering.md), checked on the source tree: every #include of a satsim header
# must name a folder the including folder may use, and no library folder may include the middleware.
#   cmake -DROOT=<source dir> -P check_layering.cmake      (CTest: `layering`)
# Fails (FATAL_ERROR) listing every offending line as file:line: include (rule).
if(NOT ROOT)
  message(FATAL_ERROR "ROOT is not set")
endif()

# folder (relative to ROOT) | the satsim/<x>/ headers its sources (src/, include/, apps/) may include.
set(RULES
  "astro|astro"
  "link|link"
  "plant|plant astro"
  "devices|devices astro link"
  "fsw|fsw astro link"
  "groundstation|ground astro link"
  "services/runtime|runtime astro security"
  "services/recorder|recorder runtime"
  "services/security|security runtime"
)
# Library folders: not even their tests may include the middleware or the services.
set(LIBRARIES astro link plant devices fsw groundstation)
set(MIDDLEWARE "fastdds/" "fastrtps/" "fastcdr/" "satsim/runtime/" "satsim/nodes/" "satsim/recorder/" "satsim/security/")

set(violations "")
set(checked 0)
foreach(rule IN LISTS RULES)
  string(REPLACE "|" ";" parts "${rule}")
  list(GET parts 0 folder)
  list(GET parts 1 allowed_text)
  string(REPLACE " " ";" allowed "${allowed_text}")
  file(GLOB_RECURSE sources "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.cc")
  list(FIND LIBRARIES "${folder}" is_library)
  foreach(f IN LISTS sources)
    file(RELATIVE_PATH rel "${ROOT}" "${f}")
    string(REGEX MATCH "/test/" in_test "${rel}")
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    math(EXPR checked "${checked} + 1")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" inc "${line}")
      if(is_library GREATER -1)
        foreach(m IN LISTS MIDDLEWARE)
          string(FIND "${inc}" "${m}" at)
          if(at EQUAL 0)
            list(APPEND violations "${rel}: #include ${inc} (a library folder includes the middleware or the services)")
          endif()
        endforeach()
      endif()
      if(in_test)
        continue()   # tests beside the code may use the peers they test against (docs/layering.md)
      endif()
      if(inc MATCHES "^satsim/([a-z_]+)/")
        set(target "${CMAKE_MATCH_1}")
        list(FIND allowed "${target}" ok)
        if(ok EQUAL -1)
          list(APPEND violations "${rel}: #include ${inc} (${folder}/ may include only satsim/{${allowed_text}}/)")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()
# The node API (docs/layering.md): the runtime and the nodes include no middleware header, except in the
# DDS adapter's own files; no header of theirs includes Fast CDR either (only message_types.cc decodes).
set(NODE_API_FOLDERS services/runtime services/nodes)
set(DDS_ADAPTER_FILES "dds_bus\\.|dds_tap\\.|dds_types\\.|raw_type\\.|dds_profile_test\\.")
set(DDS_HEADERS "fastdds/" "fastrtps/" "satsimPubSubTypes.h" "satsimTypeObject.h")
foreach(folder IN LISTS NODE_API_FOLDERS)
  file(GLOB_RECURSE sources "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.cc")
  foreach(f IN LISTS sources)
    file(RELATIVE_PATH rel "${ROOT}" "${f}")
    get_filename_component(base "${f}" NAME)
    if(base MATCHES "^(${DDS_ADAPTER_FILES})")
      continue()
    endif()
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS lines)
      string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*$" "\\1" inc "${line}")
      set(banned ${DDS_HEADERS})
      if(base MATCHES "\\.h$")
        list(APPEND banned "fastcdr/")
      endif()
      foreach(m IN LISTS banned)
        string(FIND "${inc}" "${m}" at)
        if(at EQUAL 0)
          list(APPEND violations "${rel}: #include ${inc} (the node API and the nodes include no middleware: only the DDS adapter does)")
        endif()
      endforeach()
    endforeach()
  endforeach()
endforeach()

list(REMOVE_DUPLICATES violations)
list(LENGTH violations n)
if(n GREATER 0)
  string(REPLACE ";" "\n  " text "${violations}")
  message(FATAL_ERROR "layering: ${n} include(s) break the layering rule (docs/layering.md):\n  ${text}")
endif()
message(STATUS "layering: ${checked} files checked, every include within its layer")
