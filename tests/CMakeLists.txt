find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(tsao_tests
  test_sequences.cpp
  test_depth.cpp
  test_temporal.cpp
  test_pipeline.cpp
  test_inputs.cpp)
target_include_directories(tsao_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(tsao_tests PRIVATE tsao_harness GTest::gtest_main TBB::tbb)
target_compile_options(tsao_tests PRIVATE ${TSAO_WARNINGS})
gtest_discover_tests(tsao_tests DISCOVERY_TIMEOUT 60)

add_executable(tsao_cli_tests test_cli.cpp)
target_link_libraries(tsao_cli_tests PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(tsao_cli_tests PRIVATE TSAO_CLI_PATH="$<TARGET_FILE:tsao_cli>"
                                                  TSAO_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
target_compile_options(tsao_cli_tests PRIVATE ${TSAO_WARNINGS})
add_dependencies(tsao_cli_tests tsao_cli)
gtest_discover_tests(tsao_cli_tests DISCOVERY_TIMEOUT 60)
