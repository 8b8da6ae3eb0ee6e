# Writes OUT (a C string literal) naming the source this build compiles: the git commit, and when the
# work tree differs from it, "+dirty." and a hash of the difference. Run at every build (coupling/
# CMakeLists.txt); the file changes (and version.cc recompiles) only when the id does.
#   cmake -DSOURCE_DIR=... -DOUT=... -DCONFIG_ID=... -P BuildId.cmake
set(id "unknown source")
find_program(GIT git)
if(GIT AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc ERROR_QUIET)
  if(rc EQUAL 0)
    set(id "git ${commit}")
    execute_process(COMMAND "${GIT}" -C "${SOURCE_DIR}" diff HEAD --
                    OUTPUT_VARIABLE diff RESULT_VARIABLE rc ERROR_QUIET)
    if(rc EQUAL 0 AND NOT diff STREQUAL "")
      string(SHA1 h "${diff}")
      string(SUBSTRING "${h}" 0 12 h)
      set(id "${id}+dirty.${h}")
    endif()
  endif()
endif()
set(text "\"${id}, ${CONFIG_ID}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
