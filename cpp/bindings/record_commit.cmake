# Writes the git commit of the sources being built into OUT ("<sha>", "<sha>-dirty", or empty outside a checkout of
# this project), for snakecpp.__commit__: campaign records name the build that made their numbers.
#     cmake -DSOURCE_DIR=<project root> -DOUT=<file> -P record_commit.cmake
# Only a checkout whose top level is SOURCE_DIR counts: sources unpacked inside some other repository (an
# interpreter's own git checkout, say) must not report that repository's commit.
set(commit "")
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --show-toplevel
                  OUTPUT_VARIABLE top OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0)
    file(REAL_PATH "${top}" top)
    file(REAL_PATH "${SOURCE_DIR}" src)
  endif()
  if(rc EQUAL 0 AND top STREQUAL src)
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse HEAD
                    OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                    OUTPUT_VARIABLE changes OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    # Numbers from uncommitted code cannot be reproduced from the commit alone.
    if(changes)
      string(APPEND commit "-dirty")
    endif()
  endif()
endif()
file(WRITE "${OUT}" "${commit}\n")
