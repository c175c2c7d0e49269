find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(tsao_tests
  test_sequences.cpp
  test_depth.cpp
  test_resolution.cpp
  test_guard_band.cpp
  test_second_layer.cpp
  test_temporal.cpp
  test_accumulate.cpp
  test_pipeline.cpp
  test_inputs.cpp
  test_quality.cpp
  test_motion_metrics.cpp
  test_gltf.cpp
  test_shot.cpp
  test_capture.cpp
  test_real_files.cpp
  test_soak.cpp
  test_gtao.cpp
  test_bitmask.cpp
  test_bent.cpp
  test_cpu_rows.cpp
  test_young_taps.cpp)
target_include_directories(tsao_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(tsao_tests PRIVATE tsao_harness GTest::gtest_main TBB::tbb stb)
target_compile_options(tsao_tests PRIVATE ${TSAO_WARNINGS})
target_compile_definitions(tsao_tests PRIVATE TSAO_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(tsao_tests DISCOVERY_TIMEOUT 60)

# Every C++ file outside shaders/ as clang-format writes it (scripts/check-format.sh).
add_test(NAME Format.ClangFormatClean COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-format.sh ${PROJECT_SOURCE_DIR})

# Which way includes point: the library never includes the harness or the viewer, the harness
# layers only those below them, no include loops (scripts/check-layers.sh, docs/ARCHITECTURE.md).
add_test(NAME Layers.IncludesPointDown COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh ${PROJECT_SOURCE_DIR})
# No C++ file over about 600 lines, no function over about 100, unless it says why
# (scripts/check-sizes.sh, CONTRIBUTING.md "Size").
add_test(NAME Sizes.FilesAndFunctions COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-sizes.sh ${PROJECT_SOURCE_DIR})

# g++ has no -Wpass-failed: this compiles the CPU backend's two row-loop files with g++ and the
# library's flags (whichever compiler builds the project) and fails where a TSAO_ROW_LOOP loop
# has no vectorized instance (scripts/check-row-loops-vectorize.sh).
find_program(TSAO_GXX g++)
if(TSAO_GXX AND TSAO_CPU_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  string(JOIN " " gxx_flags -std=c++20 -O3 -DNDEBUG -march=${TSAO_CPU_ARCH} -ffp-contract=off ${TSAO_CPU_FLAGS}
         ${TSAO_CPU_GNU_FLAGS} -DGLM_FORCE_XYZW_ONLY -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/src
         -I${PROJECT_SOURCE_DIR}/shaders -I${TSAO_GENERATED_DIR})
  string(JOIN " " temporal_flags ${TSAO_CPU_GNU_TEMPORAL_FLAGS})
  add_test(NAME CpuRows.VectorizeUnderGxx
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-row-loops-vectorize.sh ${TSAO_GXX} ${PROJECT_SOURCE_DIR}
                   "${gxx_flags}" "src/cpu/stages.cpp" "src/cpu/resolution.cpp" "src/cpu/bent.cpp" "src/cpu/sliced.cpp"
                   "src/cpu/cpu_effect.cpp:${temporal_flags}")
endif()

if(TSAO_VULKAN)
  add_executable(tsao_vulkan_tests test_vulkan.cpp test_vulkan_context.cpp test_spirv.cpp)
  target_include_directories(tsao_vulkan_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
  target_link_libraries(tsao_vulkan_tests PRIVATE tsao_harness GTest::gtest_main)
  target_compile_options(tsao_vulkan_tests PRIVATE ${TSAO_WARNINGS})
  # Under ASan, lavapipe and the validation layer leak small blocks and are unloaded before
  # LeakSanitizer reports, so they cannot be suppressed by name; the validation layer itself
  # reports every Vulkan object the tests leak.
  if(TSAO_SANITIZE)
    set(TSAO_VULKAN_TEST_ENV ENVIRONMENT ASAN_OPTIONS=detect_leaks=0)
  endif()
  gtest_discover_tests(tsao_vulkan_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS vulkan ${TSAO_VULKAN_TEST_ENV})

  add_executable(tsao_viewer_tests test_viewer.cpp)
  target_link_libraries(tsao_viewer_tests PRIVATE tsao_viewer GTest::gtest_main)
  target_include_directories(tsao_viewer_tests PRIVATE ${PROJECT_SOURCE_DIR}/shaders)
  target_compile_options(tsao_viewer_tests PRIVATE ${TSAO_WARNINGS})
  gtest_discover_tests(tsao_viewer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS vulkan ${TSAO_VULKAN_TEST_ENV})

  # The window under a virtual X display (xvfb-run, from Debian's xvfb; scripts/setup.sh).
  # -noreset: by default Xvfb resets when its last client disconnects, and a window opened
  # during that reset (the second test, after the first closed its window) cannot connect.
  find_program(XVFB_RUN xvfb-run)
  if(TSAO_WINDOW AND XVFB_RUN)
    add_executable(tsao_window_tests test_window.cpp)
    target_link_libraries(tsao_window_tests PRIVATE tsao_viewer GTest::gtest_main stb)
    target_compile_options(tsao_window_tests PRIVATE ${TSAO_WARNINGS})
    target_compile_definitions(tsao_window_tests PRIVATE TSAO_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
    add_test(NAME Window.UnderXvfb
             COMMAND ${XVFB_RUN} -a -s "-screen 0 1024x768x24 -noreset" $<TARGET_FILE:tsao_window_tests>)
    set_tests_properties(Window.UnderXvfb PROPERTIES LABELS vulkan ${TSAO_VULKAN_TEST_ENV})
  endif()
endif()

add_executable(tsao_cli_tests test_cli.cpp test_cli_inputs.cpp test_cli_bench.cpp)
target_link_libraries(tsao_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json stb fmt::fmt)
target_compile_definitions(tsao_cli_tests PRIVATE TSAO_CLI_PATH="$<TARGET_FILE:tsao_cli>"
                                                  TSAO_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
target_compile_options(tsao_cli_tests PRIVATE ${TSAO_WARNINGS})
add_dependencies(tsao_cli_tests tsao_cli)
gtest_discover_tests(tsao_cli_tests DISCOVERY_TIMEOUT 60)

# The `tsao` command lines in the README and the docs: every verb exists and every option they
# name is in that verb's --help (scripts/check-doc-commands.sh).
file(GLOB tsao_docs ${PROJECT_SOURCE_DIR}/docs/*.md ${PROJECT_SOURCE_DIR}/docs/log/*.md)
add_test(NAME Docs.CommandsMatchTheirHelp
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-doc-commands.sh $<TARGET_FILE:tsao_cli>
                 ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CONTRIBUTING.md ${tsao_docs})

# The docs' relative links and heading anchors resolve (the dated sections moved to docs/log/).
add_test(NAME Docs.LinksResolve
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-doc-links.sh ${PROJECT_SOURCE_DIR}/README.md
                 ${PROJECT_SOURCE_DIR}/CONTRIBUTING.md ${tsao_docs})

# The shared per-pixel math must compile as GLSL too (the Vulkan backend's source).
find_program(GLSLC glslc)
find_program(SPIRV_VAL spirv-val)
if(GLSLC AND SPIRV_VAL)
  add_test(NAME SharedMath.CompilesAsGlsl
           COMMAND sh -c "\"${GLSLC}\" --target-env=vulkan1.2 -Werror -I \"${PROJECT_SOURCE_DIR}/shaders\" \
                          -o shared_math.spv \"${CMAKE_CURRENT_SOURCE_DIR}/glsl/shared_math.comp\" && \
                          \"${SPIRV_VAL}\" --target-env vulkan1.2 shared_math.spv"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
else()
  message(FATAL_ERROR "glslc and spirv-val are required (scripts/setup.sh installs glslc and spirv-tools)")
endif()

# Consumption: an outside project (examples/vulkan_integration) builds against tsao through
# find_package after `cmake --install`, and through add_subdirectory, and records the effect.
# Not in the sanitizer build, whose library needs the sanitizer runtime at link time.
if(TSAO_VULKAN AND NOT TSAO_SANITIZE)
  foreach(mode find_package add_subdirectory)
    add_test(NAME Consumption.${mode}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumption/consume.sh ${mode} ${PROJECT_SOURCE_DIR}
                     ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consume_${mode})
    set_tests_properties(Consumption.${mode} PROPERTIES TIMEOUT 600 LABELS vulkan)
  endforeach()
endif()
