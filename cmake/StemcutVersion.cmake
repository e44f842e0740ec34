# Writes stemcut/version.h with the project version and the git commit of the
# source tree at configure time. A commit made after configuring re-runs
# configure (the ref files are configure dependencies).

set(STEMCUT_GIT_COMMIT "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${PROJECT_SOURCE_DIR}/.git")
  execute_process(
    COMMAND "${GIT_EXECUTABLE}" rev-parse --short=12 HEAD
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}"
    OUTPUT_VARIABLE _commit
    OUTPUT_STRIP_TRAILING_WHITESPACE
    ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _commit)
    set(STEMCUT_GIT_COMMIT "${_commit}")
  endif()
  foreach(_ref HEAD refs/heads/main index)
    if(EXISTS "${PROJECT_SOURCE_DIR}/.git/${_ref}")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/.git/${_ref}")
    endif()
  endforeach()
endif()

set(STEMCUT_GENERATED_INCLUDE_DIR "${PROJECT_BINARY_DIR}/generated/include")
configure_file("${PROJECT_SOURCE_DIR}/cmake/version.h.in"
               "${STEMCUT_GENERATED_INCLUDE_DIR}/stemcut/version.h" @ONLY)
