#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace gd::testing {

// The folder with real third-party data (../shared/data), or empty when absent.
std::filesystem::path SharedDataDir();

// A fresh, empty folder under the system temp dir, removed when the object dies.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void WriteFile(const std::filesystem::path& path, const std::string& bytes);
std::string ReadFile(const std::filesystem::path& path);

}  // namespace gd::testing

// Skips the current test, with a message naming the folder, when shared data is absent.
#define GD_REQUIRE_SHARED_DATA()                                                 \
  do {                                                                           \
    if (::gd::testing::SharedDataDir().empty())                                  \
      GTEST_SKIP() << "needs ../shared/data beside the checkout (" GD_SHARED_DIR \
                      "/data); not found";                                       \
  } while (0)
