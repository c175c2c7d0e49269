find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(tsao_tests
  test_sequences.cpp)
target_include_directories(tsao_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/shaders)
target_link_libraries(tsao_tests PRIVATE tsao_harness GTest::gtest_main TBB::tbb)
target_compile_options(tsao_tests PRIVATE ${TSAO_WARNINGS})
gtest_discover_tests(tsao_tests DISCOVERY_TIMEOUT 60)
