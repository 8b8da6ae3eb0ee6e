# Shared build settings and the one helper that adds a test executable.

# rockcreep_target_defaults(<target>): warnings, sanitizers, include root.
function(rockcreep_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(ROCKCREEP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# rockcreep_add_test(NAME <name> SOURCES <files...> LIBS <libs...> [LABELS <labels...>] [TIMEOUT <s>]
#                    [COSTS <Suite.Test>=<s> ...] [TWO_CORES <Suite.Test> ...])
# One GoogleTest executable per component; each TEST is registered with ctest through gtest_discover_tests.
# COSTS: rough run times of the long tests. ctest -j starts the costliest first; on a clean clone it has no
# timings of earlier runs, and a long test started last leaves a core idle at the end.
# TWO_CORES: tests that run two processes or threads side by side (PROCESSORS 2: ctest -j2 runs nothing
# beside them).
function(rockcreep_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS;COSTS;TWO_CORES" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  rockcreep_target_defaults(${T_NAME})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  include(GoogleTest)
  gtest_discover_tests(${T_NAME}
    TEST_PREFIX "${T_NAME}."
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
               ENVIRONMENT "ROCKCREEP_SOURCE_DIR=${PROJECT_SOURCE_DIR};ROCKCREEP_BINARY_DIR=${PROJECT_BINARY_DIR}"
    DISCOVERY_TIMEOUT 60)
  if(T_COSTS OR T_TWO_CORES)
    # The tests exist at ctest time only (discovered), so their properties are set by a file included after
    # them.
    set(properties_file ${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_properties.cmake)
    set(text "")
    foreach(c ${T_COSTS})
      string(REPLACE "=" ";" pair "${c}")
      list(GET pair 0 test)
      list(GET pair 1 cost)
      string(APPEND text "set_tests_properties(${T_NAME}.${test} PROPERTIES COST ${cost})\n")
    endforeach()
    foreach(test ${T_TWO_CORES})
      string(APPEND text "set_tests_properties(${T_NAME}.${test} PROPERTIES PROCESSORS 2)\n")
    endforeach()
    file(WRITE ${properties_file} "${text}")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${properties_file})
  endif()
endfunction()
