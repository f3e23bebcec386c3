# Writes generated/sphero/git_version.hpp with `git describe --always --dirty --tags` of the
# source tree. Run at every build (target sphero_git_version), not only at configure time: a
# rebuild after a commit, a checkout or an edit records the code it was built from. The header is
# rewritten only when the text changes, so an unchanged tree recompiles nothing.
#   cmake -DSOURCE_DIR=... -DOUTPUT=... [-DGIT_EXECUTABLE=...] -P WriteGitVersion.cmake
set(version "unknown")
if(GIT_EXECUTABLE AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" describe --always --dirty --tags
    WORKING_DIRECTORY "${SOURCE_DIR}"
    OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
    RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND described)
    set(version "${described}")
  endif()
endif()
set(text "// Generated at build time by cmake/WriteGitVersion.cmake; do not edit.
#pragma once
#define SPHERO_GIT_VERSION \"${version}\"
")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
