# cmake/WriteGitVersion.cmake, the build-time code version: it writes what `git describe
# --always --dirty --tags` says of the source tree ("unknown" without git or a repository),
# leaves an up-to-date header untouched (an unchanged tree recompiles nothing) and rewrites a
# stale one (a rebuild after a commit records the new version).
#   cmake -DSOURCE_DIR=... -DWORK_DIR=... [-DGIT_EXECUTABLE=...] -P test_git_version.cmake
set(script "${SOURCE_DIR}/cmake/WriteGitVersion.cmake")
set(out "${WORK_DIR}/git_version_test/git_version.hpp")
file(REMOVE_RECURSE "${WORK_DIR}/git_version_test")
set(args -DSOURCE_DIR=${SOURCE_DIR} -DOUTPUT=${out})
if(GIT_EXECUTABLE)
  list(APPEND args -DGIT_EXECUTABLE=${GIT_EXECUTABLE})
endif()

set(want "unknown")
if(GIT_EXECUTABLE AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --tags
    WORKING_DIRECTORY "${SOURCE_DIR}" OUTPUT_VARIABLE want OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT want)
    set(want "unknown")
  endif()
endif()

execute_process(COMMAND ${CMAKE_COMMAND} ${args} -P ${script} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT EXISTS "${out}")
  message(FATAL_ERROR "WriteGitVersion.cmake failed (${rc}) or wrote no ${out}")
endif()
file(READ "${out}" text)
if(NOT text MATCHES "#define SPHERO_GIT_VERSION \"${want}\"")
  message(FATAL_ERROR "the header does not name \"${want}\":\n${text}")
endif()

# Up to date: left alone (its modification time does not move).
file(TIMESTAMP "${out}" t0 "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -E sleep 1.1)
execute_process(COMMAND ${CMAKE_COMMAND} ${args} -P ${script})
file(TIMESTAMP "${out}" t1 "%s")
if(NOT t0 STREQUAL t1)
  message(FATAL_ERROR "an up-to-date header was rewritten (${t0} -> ${t1})")
endif()

# Stale: rewritten with the current version.
file(WRITE "${out}" "#define SPHERO_GIT_VERSION \"0000000\"\n")
execute_process(COMMAND ${CMAKE_COMMAND} ${args} -P ${script})
file(READ "${out}" text)
if(NOT text MATCHES "#define SPHERO_GIT_VERSION \"${want}\"")
  message(FATAL_ERROR "a stale header was not rewritten:\n${text}")
endif()
message(STATUS "git version header: ${want}, rewritten only when stale")
