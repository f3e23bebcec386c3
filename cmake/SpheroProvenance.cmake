# Provenance recorded in every result and checkpoint: code version, compiler, flags.
# The instruction set is read from the compiler's predefined macros in provenance.cpp.
find_package(Git QUIET)
# The code version is read at every build (cmake/WriteGitVersion.cmake), once here so that the
# header exists before the first build.
set(_sphero_git_args -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
  -DOUTPUT=${CMAKE_BINARY_DIR}/generated/sphero/git_version.hpp)
if(GIT_FOUND)
  list(APPEND _sphero_git_args -DGIT_EXECUTABLE=${GIT_EXECUTABLE})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} ${_sphero_git_args}
  -P ${CMAKE_CURRENT_LIST_DIR}/WriteGitVersion.cmake)
add_custom_target(sphero_git_version
  COMMAND ${CMAKE_COMMAND} ${_sphero_git_args} -P ${CMAKE_CURRENT_LIST_DIR}/WriteGitVersion.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/sphero/git_version.hpp
  COMMENT "Reading the code version (git describe)" VERBATIM)
string(TOUPPER "${CMAKE_BUILD_TYPE}" _sphero_bt)
set(SPHERO_BUILD_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_sphero_bt}} -fno-math-errno -fno-trapping-math -ffp-contract=off")
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  string(APPEND SPHERO_BUILD_FLAGS " -O3")
endif()
if(SPHERO_NATIVE)
  string(APPEND SPHERO_BUILD_FLAGS " -march=native")
endif()
if(SPHERO_SANITIZE)
  string(APPEND SPHERO_BUILD_FLAGS " -fsanitize=address,undefined")
endif()
string(STRIP "${SPHERO_BUILD_FLAGS}" SPHERO_BUILD_FLAGS)
configure_file(${CMAKE_CURRENT_LIST_DIR}/build_info.hpp.in
  ${CMAKE_BINARY_DIR}/generated/sphero/build_info.hpp @ONLY)
