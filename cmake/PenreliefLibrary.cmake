# penrelief_add_library(NAME SOURCES ... [PUBLIC deps ...] [PRIVATE deps ...])
# One static library per room, penrelief_NAME with the alias penrelief::NAME,
# includes from the project root, the project's warnings and sanitizers.
function(penrelief_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(penrelief_${name} STATIC ${ARG_SOURCES})
  add_library(penrelief::${name} ALIAS penrelief_${name})
  target_include_directories(penrelief_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(penrelief_${name}
    PUBLIC ${ARG_PUBLIC} penrelief_warnings penrelief_sanitizers
    PRIVATE ${ARG_PRIVATE})
endfunction()
