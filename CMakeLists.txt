cmake_minimum_required(VERSION 3.25)
project(tsao VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# As a subproject (add_subdirectory) tsao builds only the library by default.
option(TSAO_BUILD_HARNESS "Build the evaluation harness and the tsao command" ${PROJECT_IS_TOP_LEVEL})
option(TSAO_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(TSAO_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(TSAO_BUILD_EXAMPLES "Build the integration example" ${PROJECT_IS_TOP_LEVEL})
option(TSAO_VULKAN "Build the Vulkan backend" ON)
option(TSAO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TSAO_FUZZ "Build the libFuzzer targets (clang; the asan preset turns it on)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Vulkan structs are initialized as {VK_STRUCTURE_TYPE_...}: the rest is zeroed by design.
set(TSAO_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Werror -Wno-missing-field-initializers)
# The CPU backend runs the shared per-pixel steps over rows in SIMD lanes; x86-64-v3 (AVX2,
# FMA: 8 lanes and hardware gathers; Intel 2013, AMD 2015 on) is the default, x86-64-v2
# (SSE4.2) the minimum (floor must be an instruction). Measured: docs/log/PERFORMANCE.md.
set(TSAO_CPU_ARCH "x86-64-v3" CACHE STRING "-march for the CPU backend (empty: compiler default)")
if(TSAO_CPU_ARCH AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=${TSAO_CPU_ARCH})
endif()
# GCC fuses a * b + c across statements by default (-ffp-contract=fast): with it, GTAO's raw
# AO on the CPU differs from the Vulkan backend's by up to 0.12 on some pixels (one slice of
# three steps a side reacts to a rounding at a depth edge; Vulkan.ParityHoldsForGtao fails).
# clang fuses only within one expression and matches; so does GCC with contraction off.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-ffp-contract=off)
endif()
if(TSAO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TSAO_FUZZ)
  # Coverage for libFuzzer in every object; only the fuzz targets link libFuzzer's main.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TSAO_FUZZ needs clang (libFuzzer)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)

# The blue-noise table of the stbn and r2-blue sample sequences, generated at build time.
add_executable(tsao_make_blue_noise tools/make_blue_noise.cpp)
set(TSAO_GENERATED_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${TSAO_GENERATED_DIR}/blue_noise.inc
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TSAO_GENERATED_DIR}
  COMMAND tsao_make_blue_noise ${TSAO_GENERATED_DIR}/blue_noise.inc
  DEPENDS tsao_make_blue_noise
  COMMENT "Generating the 32x32x16 spatiotemporal blue-noise table"
  VERBATIM)

# --- libtsao: the effect (settings, constants, CPU backend) ---
add_library(tsao
  src/core/status.cpp
  src/core/settings.cpp
  src/core/sequences.cpp
  src/core/blue_noise.cpp
  ${TSAO_GENERATED_DIR}/blue_noise.inc
  src/core/frame_constants.cpp
  src/core/bent_normal.cpp
  src/cpu/stages.cpp
  src/cpu/sliced.cpp
  src/cpu/resolution.cpp
  src/cpu/bent.cpp
  src/cpu/young.cpp
  src/cpu/cpu_effect.cpp)
add_library(tsao::tsao ALIAS tsao)
target_include_directories(tsao
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/shaders ${TSAO_GENERATED_DIR})
target_link_libraries(tsao PUBLIC glm::glm PRIVATE TBB::tbb fmt::fmt)
# glm's vectors alias x/r/s in unions, which keeps GCC from holding them in registers; plain
# members made the CPU backend faster (272 -> 235 ms at 1080p, docs/log/PERFORMANCE.md). Public: every translation
# unit must see the same glm types.
target_compile_definitions(tsao PUBLIC GLM_FORCE_XYZW_ONLY)
# -fopenmp-simd: honour `#pragma omp simd` (no OpenMP runtime). -fno-math-errno: sqrt becomes an
# instruction the row loops can vectorize (tsao never reads errno). -fno-trapping-math (clang's
# default, not g++'s): g++ may then compute a branch's float operations in every lane and select,
# which is what vectorizes the row loops' conditions; tsao never reads the floating-point
# exception flags, and the values are the same.
set(TSAO_CPU_FLAGS -fopenmp-simd -fno-math-errno -fno-trapping-math)
# clang on x86-64 Linux: calls to pow in a row loop go to glibc's vector variants (libmvec,
# which libm's linker script brings in as needed), so that GTAO's power does not take each SIMD
# lane apart (7% of the CPU's GTAO frame went to scalar powf; docs/log/PERFORMANCE.md, 2026-12-23).
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND CMAKE_SYSTEM_NAME STREQUAL "Linux" AND
   CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(TSAO_CPU_CLANG_FLAGS -fveclib=libmvec)
endif()
# g++ only: if-convert branches that join more than 4 ways (its default), as its `omp simd` would
# (see TSAO_ROW_LOOP in src/cpu/kernels.h): the AO set-up's normal reconstruction has such joins.
set(TSAO_CPU_GNU_FLAGS --param=max-tree-if-conversion-phi-args=64)
# And in the temporal pass (cpu_effect.cpp): unswitch its row loops, however long, on the
# conditions that stay loop-invariant once the option bits are folded (a parameter of zero, say),
# since g++ 12 cannot vectorize a select on a loop-invariant condition (docs/log/PERFORMANCE.md,
# 2026-12-18, g++). The test CpuRows.VectorizeUnderGxx checks every row loop with these flags.
set(TSAO_CPU_GNU_TEMPORAL_FLAGS --param=max-unswitch-insns=5000)
target_compile_options(tsao PRIVATE ${TSAO_WARNINGS} ${TSAO_CPU_FLAGS} ${TSAO_CPU_CLANG_FLAGS}
                                    $<$<CXX_COMPILER_ID:GNU>:${TSAO_CPU_GNU_FLAGS}>)
set_source_files_properties(src/cpu/cpu_effect.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:${TSAO_CPU_GNU_TEMPORAL_FLAGS}>")

if(TSAO_VULKAN)
  find_package(Vulkan REQUIRED)
  find_program(GLSLC glslc REQUIRED)
  find_program(SPIRV_VAL spirv-val REQUIRED)
  set(TSAO_SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spirv)
  file(MAKE_DIRECTORY ${TSAO_SPIRV_DIR})
  set(TSAO_SPIRV_INCS)
  # tsao_shader(NAME SOURCE [-DDEFINE ...]): SOURCE -> NAME.spv (validated) -> NAME.inc (uint32 list).
  function(tsao_shader name source)
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/shaders/vk/${source})
    set(spv ${TSAO_SPIRV_DIR}/${name}.spv)
    set(inc ${TSAO_SPIRV_DIR}/${name}.inc)
    set(flags --target-env=vulkan1.2 -Werror -O -I${CMAKE_CURRENT_SOURCE_DIR}/shaders
              -I${CMAKE_CURRENT_SOURCE_DIR}/shaders/vk ${ARGN})
    add_custom_command(OUTPUT ${inc}
      COMMAND ${GLSLC} ${flags} -MD -MF ${inc}.d -MT ${inc} -o ${spv} ${src}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.2 ${spv}
      COMMAND ${GLSLC} ${flags} -mfmt=num -o ${inc} ${src}
      DEPENDS ${src}
      DEPFILE ${inc}.d
      COMMENT "glslc ${source} -> ${name}.spv (spirv-val)"
      VERBATIM)
    set(TSAO_SPIRV_INCS ${TSAO_SPIRV_INCS} ${inc} PARENT_SCOPE)
  endfunction()
  tsao_shader(chain chain.comp)
  tsao_shader(mip mip.comp)
  tsao_shader(ao ao.comp)
  tsao_shader(ao_temporal ao.comp -DTSAO_FUSED_TEMPORAL=1)
  tsao_shader(temporal temporal.comp)
  tsao_shader(blur_x blur.comp -DTSAO_BLUR_AXIS=0 -DTSAO_OUT_FORMAT=r16f -DTSAO_SRC_FORMAT=rgba16f)
  tsao_shader(blur_x_raw blur.comp -DTSAO_BLUR_AXIS=0 -DTSAO_OUT_FORMAT=r16f -DTSAO_SRC_FORMAT=rgba16f)
  tsao_shader(blur_y_r8 blur.comp -DTSAO_BLUR_AXIS=1 -DTSAO_OUT_FORMAT=r8 -DTSAO_SRC_FORMAT=r16f)
  tsao_shader(blur_y_r16f blur.comp -DTSAO_BLUR_AXIS=1 -DTSAO_OUT_FORMAT=r16f -DTSAO_SRC_FORMAT=r16f)
  tsao_shader(blur_y_r32f blur.comp -DTSAO_BLUR_AXIS=1 -DTSAO_OUT_FORMAT=r32f -DTSAO_SRC_FORMAT=r16f)
  # The fused blur reads the history (RG16F); without accumulation the two-pass path is used.
  tsao_shader(blur2d_r8 blur2d.comp -DTSAO_OUT_FORMAT=r8 -DTSAO_SRC_FORMAT=rgba16f)
  tsao_shader(blur2d_r16f blur2d.comp -DTSAO_OUT_FORMAT=r16f -DTSAO_SRC_FORMAT=rgba16f)
  tsao_shader(blur2d_r32f blur2d.comp -DTSAO_OUT_FORMAT=r32f -DTSAO_SRC_FORMAT=rgba16f)
  tsao_shader(downsample downsample.comp)
  tsao_shader(upsample_r8 upsample.comp -DTSAO_OUT_FORMAT=r8)
  tsao_shader(upsample_r16f upsample.comp -DTSAO_OUT_FORMAT=r16f)
  tsao_shader(upsample_r32f upsample.comp -DTSAO_OUT_FORMAT=r32f)
  tsao_shader(bent bent.comp)
  tsao_shader(bent_upsample bent_upsample.comp)
  add_custom_target(tsao_spirv DEPENDS ${TSAO_SPIRV_INCS})
  target_sources(tsao PRIVATE src/vulkan/context.cpp src/vulkan/context_record.cpp src/vulkan/pipelines.cpp src/vulkan/shaders.cpp)
  add_dependencies(tsao tsao_spirv)
  target_include_directories(tsao PRIVATE ${TSAO_SPIRV_DIR})
  target_link_libraries(tsao PUBLIC Vulkan::Vulkan)
  target_compile_definitions(tsao PUBLIC TSAO_HAS_VULKAN=1)
endif()

# Installation: the library, its public headers and a package configuration.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS tsao EXPORT tsaoTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/tsao DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT tsaoTargets NAMESPACE tsao:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsao)
configure_package_config_file(cmake/tsaoConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/tsaoConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsao)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tsaoConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tsaoConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tsaoConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tsao)

if(TSAO_BUILD_HARNESS)
  find_package(embree 3 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(TinyGLTF REQUIRED)
  find_package(OpenEXR REQUIRED CONFIG)
  find_package(GIF 5 REQUIRED)
  add_library(tsao_harness STATIC
    # frame sources: built-in scenes, glTF files with shots, engine captures
    src/harness/scene/builtin_scene.cpp
    src/harness/scene/lab_scenes.cpp
    src/harness/scene/thin.cpp
    src/harness/scene/gbuffer.cpp
    src/harness/scene/frame_state.cpp
    src/harness/formats/gltf_accessor.cpp
    src/harness/formats/gltf_document.cpp
    src/harness/formats/gltf_builder.cpp
    src/harness/sources/gltf_scene.cpp
    src/harness/formats/shot.cpp
    src/harness/sources/shot_scene.cpp
    src/harness/sources/frame_source.cpp
    src/harness/sources/scene_source.cpp
    src/harness/formats/capture_format.cpp
    src/harness/sources/capture_source.cpp
    # a run: configurations, metrics, outputs
    src/harness/run/configurations.cpp
    src/harness/metrics/metrics.cpp
    src/harness/run/run_metrics.cpp
    src/harness/run/run_outputs.cpp
    src/harness/run/run.cpp
    src/harness/run/tune.cpp
    src/harness/run/bench.cpp
    # files and reports
    src/harness/io/exr_io.cpp
    src/harness/io/file_bytes.cpp
    src/harness/io/json_reader.cpp
    src/harness/io/image_io.cpp
    src/harness/run/report_html.cpp
    src/harness/io/progress.cpp)
  target_include_directories(tsao_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
  target_link_libraries(tsao_harness PUBLIC tsao glm::glm nlohmann_json::nlohmann_json fmt::fmt
                                     PRIVATE embree TBB::tbb stb TinyGLTF::TinyGLTF OpenEXR::OpenEXR
                                             OpenEXR::OpenEXRUtil GIF::GIF)
  target_compile_options(tsao_harness PRIVATE ${TSAO_WARNINGS})
  if(TSAO_VULKAN)
    target_sources(tsao_harness PRIVATE src/harness/vulkan/vulkan_device.cpp src/harness/vulkan/vulkan_resources.cpp src/harness/vulkan/vulkan_effect.cpp)
  endif()

  if(TSAO_VULKAN)
    # tsao view (src/viewer/): a raster G-buffer, tsao and a composite in one frame; headless
    # always, in a window with GLFW and Dear ImGui (Debian: libglfw3-dev, libimgui-dev).
    set(TSAO_VIEWER_INCS)
    set(saved_incs ${TSAO_SPIRV_INCS})
    set(TSAO_SPIRV_INCS)
    tsao_shader(viewer_gbuffer_vert ../viewer/gbuffer.vert)
    tsao_shader(viewer_gbuffer_frag ../viewer/gbuffer.frag)
    tsao_shader(viewer_gbuffer_layer_vert ../viewer/gbuffer_layer.vert)
    tsao_shader(viewer_gbuffer_layer_frag ../viewer/gbuffer_layer.frag)
    tsao_shader(viewer_composite ../viewer/composite.comp)
    set(TSAO_VIEWER_INCS ${TSAO_SPIRV_INCS})
    set(TSAO_SPIRV_INCS ${saved_incs})
    add_custom_target(tsao_viewer_spirv DEPENDS ${TSAO_VIEWER_INCS})
    add_library(tsao_viewer STATIC src/viewer/raster_pipelines.cpp src/viewer/raster_record.cpp src/viewer/renderer.cpp
                src/viewer/viewer.cpp)
    add_dependencies(tsao_viewer tsao_viewer_spirv)
    target_include_directories(tsao_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src PRIVATE ${TSAO_SPIRV_DIR}
                                                  ${CMAKE_CURRENT_SOURCE_DIR}/shaders)
    target_link_libraries(tsao_viewer PUBLIC tsao_harness PRIVATE fmt::fmt)
    target_compile_options(tsao_viewer PRIVATE ${TSAO_WARNINGS})
    # The window: GLFW, and Dear ImGui's core library with its GLFW and Vulkan backends, which
    # Debian ships as sources to compile (under the package's documentation folder).
    find_package(PkgConfig)
    if(PkgConfig_FOUND)
      pkg_check_modules(GLFW3 IMPORTED_TARGET glfw3)
      pkg_check_modules(IMGUI IMPORTED_TARGET imgui)
    endif()
    set(TSAO_IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
    if(GLFW3_FOUND AND IMGUI_FOUND AND EXISTS ${TSAO_IMGUI_BACKENDS}/imgui_impl_vulkan.cpp)
      add_library(tsao_imgui_backends STATIC ${TSAO_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
                                             ${TSAO_IMGUI_BACKENDS}/imgui_impl_vulkan.cpp)
      target_include_directories(tsao_imgui_backends PUBLIC /usr/include/imgui/backends)
      target_link_libraries(tsao_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::GLFW3 Vulkan::Vulkan)
      target_sources(tsao_viewer PRIVATE src/viewer/window.cpp src/viewer/window_swapchain.cpp src/viewer/window_panel.cpp)
      target_link_libraries(tsao_viewer PUBLIC tsao_imgui_backends)
      target_compile_definitions(tsao_viewer PUBLIC TSAO_HAS_WINDOW=1)
      set(TSAO_WINDOW ON)
    else()
      message(STATUS "tsao view: no window (needs libglfw3-dev and libimgui-dev); --headless only")
      set(TSAO_WINDOW OFF)
    endif()
  endif()

  add_executable(tsao_cli apps/tsao/main.cpp apps/tsao/cli_util.cpp apps/tsao/run_command.cpp apps/tsao/capture_command.cpp
                        apps/tsao/info_command.cpp apps/tsao/tune_command.cpp apps/tsao/bench_command.cpp)
  set_target_properties(tsao_cli PROPERTIES OUTPUT_NAME tsao)
  target_link_libraries(tsao_cli PRIVATE tsao_harness CLI11::CLI11 fmt::fmt)
  target_compile_options(tsao_cli PRIVATE ${TSAO_WARNINGS})
  if(TSAO_VULKAN)
    target_sources(tsao_cli PRIVATE apps/tsao/view_command.cpp)
    target_link_libraries(tsao_cli PRIVATE tsao_viewer)
    target_compile_definitions(tsao_cli PRIVATE TSAO_HAS_VIEWER=1)
  endif()
endif()

if(TSAO_BUILD_EXAMPLES AND TSAO_VULKAN)
  add_subdirectory(examples/vulkan_integration)
endif()

if(TSAO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(TSAO_FUZZ AND TSAO_BUILD_HARNESS)
  add_subdirectory(fuzz)
endif()

if(TSAO_BUILD_BENCH AND TSAO_BUILD_HARNESS)
  find_package(benchmark REQUIRED)
  add_executable(tsao_bench_cpu bench/bench_cpu.cpp)
  target_link_libraries(tsao_bench_cpu PRIVATE tsao_harness benchmark::benchmark)
  target_compile_options(tsao_bench_cpu PRIVATE ${TSAO_WARNINGS})
  if(TSAO_VULKAN)
    add_executable(tsao_bench_vulkan bench/bench_vulkan.cpp)
    target_link_libraries(tsao_bench_vulkan PRIVATE tsao_harness)
    target_compile_options(tsao_bench_vulkan PRIVATE ${TSAO_WARNINGS})
  endif()
  add_executable(tsao_measure_decisions bench/measure_decisions.cpp)
  target_link_libraries(tsao_measure_decisions PRIVATE tsao_harness)
  target_compile_options(tsao_measure_decisions PRIVATE ${TSAO_WARNINGS})
endif()
