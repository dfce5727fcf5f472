# Fuzz targets. Normally each is built with replay_main.cpp and ctest replays its
# corpus once; with STPLACE_FUZZ=ON (scripts/fuzz, clang) they link libFuzzer.
set(STPLACE_FUZZ_TARGETS problem:stplace_problem set:stplace_problem epoch:stplace_model
                         region:stplace_region bench:stplace_output)
foreach(entry ${STPLACE_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 library)
  if(STPLACE_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} fuzz_${name}.cpp replay_main.cpp)
    if(STPLACE_BUILD_TESTS)
      add_test(NAME fuzz.${name}_corpus
               COMMAND fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    endif()
  endif()
  target_link_libraries(fuzz_${name} PRIVATE ${library} stplace_warnings)
  if(NOT STPLACE_FUZZ)  # a replay of its corpus: a test program like the others
    target_compile_options(fuzz_${name} PRIVATE ${STPLACE_TEST_OPTIMIZATION})
  endif()
endforeach()
