# penrelief_git_commit(OUT DIR): the commit DIR is checked out at, as 12 hex
# digits with "-dirty" when tracked files differ from it, or "unknown" when DIR
# is not a git checkout (a tarball) or git is missing. It also makes CMake
# configure again when HEAD moves, so --version follows the checkout.
# As a script, `cmake -DSOURCE_DIR=DIR -P cmake/GitCommit.cmake` prints it.
function(penrelief_git_commit out dir)
  set(commit unknown)
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} -C ${dir} rev-parse --show-toplevel
      OUTPUT_VARIABLE top RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    # Only the project's own checkout counts, not one that happens to hold it.
    if(rc EQUAL 0 AND EXISTS "${top}" AND EXISTS "${dir}")
      file(REAL_PATH "${top}" top)
      file(REAL_PATH "${dir}" real_dir)
    endif()
    if(rc EQUAL 0 AND "${top}" STREQUAL "${real_dir}")
      execute_process(COMMAND ${GIT_EXECUTABLE} -C ${dir} describe --always --dirty --abbrev=12
          --match=NoTagMatchesThis
        OUTPUT_VARIABLE described RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(rc EQUAL 0 AND described MATCHES "^[0-9a-f]+(-dirty)?$")
        set(commit ${described})
        if(CMAKE_SCRIPT_MODE_FILE STREQUAL "")
          execute_process(COMMAND ${GIT_EXECUTABLE} -C ${dir} rev-parse --git-path HEAD
            OUTPUT_VARIABLE watched OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
            WORKING_DIRECTORY ${dir})
          execute_process(COMMAND ${GIT_EXECUTABLE} -C ${dir} symbolic-ref -q HEAD
            OUTPUT_VARIABLE ref OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
          if(ref)
            execute_process(COMMAND ${GIT_EXECUTABLE} -C ${dir} rev-parse --git-path ${ref}
              OUTPUT_VARIABLE ref_path OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
              WORKING_DIRECTORY ${dir})
            string(APPEND watched "\n${ref_path}")
          endif()
          string(REPLACE "\n" ";" watched "${watched}")
          foreach(f IN LISTS watched)
            if(NOT IS_ABSOLUTE "${f}")
              set(f "${dir}/${f}")
            endif()
            if(EXISTS "${f}")
              set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${f}")
            endif()
          endforeach()
        endif()
      endif()
    endif()
  endif()
  set(${out} ${commit} PARENT_SCOPE)
endfunction()

if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  penrelief_git_commit(commit "${SOURCE_DIR}")
  message("${commit}")
endif()
