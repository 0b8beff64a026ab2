# penrelief_embed_files(TARGET FUNCTION FILE...): compiles FILEs into TARGET as
# `std::string_view FUNCTION(std::string_view name)` (in namespace penrelief::gl,
# declared in the generated FUNCTION.h), looked up by file name; an unknown
# name throws a data Error. Shaders thus ship inside the binary.
set(PENRELIEF_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/embed_run.cmake" CACHE INTERNAL "")
function(penrelief_embed_files target function)
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/embedded")
  set(out_cc "${out_dir}/${function}.cc")
  set(out_h "${out_dir}/${function}.h")
  set(files "")
  foreach(f ${ARGN})
    get_filename_component(abs "${f}" ABSOLUTE)
    list(APPEND files "${abs}")
  endforeach()
  string(REPLACE ";" "|" file_arg "${files}")
  add_custom_command(
    OUTPUT "${out_cc}" "${out_h}"
    COMMAND ${CMAKE_COMMAND} -DFUNCTION=${function} "-DFILES=${file_arg}" -DOUT_CC=${out_cc}
            -DOUT_H=${out_h} -P "${PENRELIEF_EMBED_SCRIPT}"
    DEPENDS ${files} "${PENRELIEF_EMBED_SCRIPT}"
    COMMENT "Embedding ${function}"
    VERBATIM)
  target_sources(${target} PRIVATE "${out_cc}" "${out_h}")
  target_include_directories(${target} PUBLIC "${out_dir}")
endfunction()
