# Writes OUT (a header defining MPPI_JUMP_GIT_COMMIT) from `git describe` of SOURCE_DIR, at every
# build, and only when the text changes, so that a build directory configured at one commit and
# built at another stamps the commit it was built from ("unknown" outside a git checkout,
# "-dirty" with local changes). Run with cmake -DSOURCE_DIR=... -DOUT=... -P build_commit.cmake.
execute_process(COMMAND git -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE status)
if(NOT status EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
endif()
set(text "#pragma once\n#define MPPI_JUMP_GIT_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
