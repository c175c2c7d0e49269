// A test's own output folder, emptied: under the build's test folder (TSAO_TEST_TMP, which each
// test target defines), never a shared folder under the system's temp directory.
#ifndef TSAO_TESTS_TEST_DIRS_H
#define TSAO_TESTS_TEST_DIRS_H

#include <filesystem>
#include <string>

namespace tsao::test {

inline std::filesystem::path freshDir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(TSAO_TEST_TMP) / name;
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace tsao::test

#endif
