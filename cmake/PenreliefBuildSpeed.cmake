# How a clean build stays fast on two cores: precompiled headers for the
# standard library, GLM and (for the tests) GoogleTest, parsed once per build
# instead of once per translation unit; penrelief_build_speed(DIR) gives them
# to every target under DIR, so a new room or test gets them without asking.
# (The tests' own code compiles at -O1: tests/CMakeLists.txt.)

# Only GCC's PCH is used: the fuzz build (clang, -fsanitize=fuzzer) compiles without.
set(penrelief_pch_default OFF)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT PENRELIEF_FUZZ)
  set(penrelief_pch_default ON)
endif()
option(PENRELIEF_PCH "Precompiled headers for the standard library, GLM and GoogleTest"
       ${penrelief_pch_default})

# Headers most rooms include; more (<filesystem>, <chrono>, <thread> ...) made
# every unit load a larger PCH and the clean build slower, as measured.
set(penrelief_pch_headers
  <algorithm> <array> <cmath> <cstdint> <cstdio> <cstdlib> <cstring> <functional> <limits>
  <map> <memory> <numbers> <optional> <sstream> <string> <string_view> <utility> <vector>
  <glm/glm.hpp>)

# GCC 12 reports std::string's inlined copies as out of bounds when the standard
# headers come from a PCH (the same sources compile clean without one): the
# false positives of GCC PR 105329's family, as -Wno-restrict beside them.
if(PENRELIEF_PCH AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(penrelief_warnings INTERFACE -Wno-array-bounds -Wno-stringop-overflow
                                                      -Wno-stringop-overread)
endif()

# The PCH target NAME, built with the flags of the targets that reuse it (GCC
# checks them: a PCH built otherwise is not used). The tests' one is made in
# tests/, whose -O1 it must share.
function(penrelief_pch_target name)
  file(WRITE ${PROJECT_BINARY_DIR}/pch/${name}.cc "")
  add_library(${name} OBJECT ${PROJECT_BINARY_DIR}/pch/${name}.cc)
  target_link_libraries(${name} PRIVATE penrelief_warnings penrelief_sanitizers ${ARGN})
endfunction()

if(PENRELIEF_PCH)
  penrelief_pch_target(penrelief_pch)
  target_precompile_headers(penrelief_pch PRIVATE ${penrelief_pch_headers})
endif()

# Every library and executable under DIR, recursively: those under tests/
# reuse the tests' PCH, the rest the rooms'; a target that disables PCH (the
# firmware core, built without exceptions) takes none.
function(penrelief_build_speed dir)
  if(NOT PENRELIEF_PCH)
    return()
  endif()
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(off ${t} DISABLE_PRECOMPILE_HEADERS)
    get_target_property(src ${t} SOURCE_DIR)
    if(NOT type MATCHES "^(STATIC_LIBRARY|EXECUTABLE)$" OR off)
      continue()
    endif()
    string(FIND "${src}/" "${PROJECT_SOURCE_DIR}/tests/" under)
    if(under EQUAL 0 AND TARGET penrelief_test_pch)
      target_precompile_headers(${t} REUSE_FROM penrelief_test_pch)
    elseif(NOT under EQUAL 0)
      target_precompile_headers(${t} REUSE_FROM penrelief_pch)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    penrelief_build_speed(${d})
  endforeach()
endfunction()
