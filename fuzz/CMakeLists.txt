# libFuzzer targets for the loaders of untrusted input: shot files, glTF files, engine captures.
# Built by the `asan` preset (clang, ASan + UBSan, coverage for libFuzzer); each is also a ctest
# that fuzzes for TSAO_FUZZ_SECONDS from the seed corpus in fuzz/corpus/NAME (new inputs go to
# the build folder, never into the repository). docs/FUZZING.md has the long runs.
set(TSAO_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz target runs as a test")
enable_testing()
foreach(name shot gltf capture)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE tsao_harness)
  target_compile_options(fuzz_${name} PRIVATE ${TSAO_WARNINGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set(found ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  add_test(NAME Fuzz.${name}
           COMMAND sh -c "mkdir -p '${found}' && exec '$<TARGET_FILE:fuzz_${name}>' -max_total_time=${TSAO_FUZZ_SECONDS} \
                          -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 '${found}' '${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}'")
  set_tests_properties(Fuzz.${name} PROPERTIES TIMEOUT 900 LABELS fuzz)
endforeach()
