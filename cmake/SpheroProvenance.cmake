# Provenance recorded in every result and checkpoint: code version, compiler, flags.
# The instruction set is read from the compiler's predefined macros in provenance.cpp.
find_package(Git QUIET)
set(SPHERO_GIT_VERSION "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    OUTPUT_VARIABLE SPHERO_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT SPHERO_GIT_VERSION)
    set(SPHERO_GIT_VERSION "unknown")
  endif()
endif()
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
