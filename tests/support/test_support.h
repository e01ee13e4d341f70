#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "assets/error.h"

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

// The bytes of `values` as stored in memory, byte-swapped when `big_endian`
// (for building binary fixtures such as .npy payloads).
template <typename T>
std::string Raw(const std::vector<T>& values, bool big_endian = false) {
  std::string out;
  for (T v : values) {
    std::string bytes(sizeof(T), '\0');
    std::memcpy(bytes.data(), &v, sizeof(T));
    if (big_endian) std::reverse(bytes.begin(), bytes.end());
    out += bytes;
  }
  return out;
}

// A version-1.0 .npy file: `descr` ("<f8"), `shape` as NumPy prints it
// ("(4, 4)"), then the raw C-order data.
inline std::string Npy(const std::string& descr, const std::string& shape,
                       const std::string& data) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  header.append((10 + header.size() + 1 + 63) / 64 * 64 - 10 - header.size() - 1, ' ');
  header += '\n';
  std::string out = std::string("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

// Little-endian doubles.
inline std::string NpyF8(const std::string& shape, const std::vector<double>& values) {
  return Npy("<f8", shape, Raw(values));
}

// The message of the gd::InputError that `f` throws, or "" when it throws none.
inline std::string InputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void WriteFile(const std::filesystem::path& path, const std::string& bytes);
std::string ReadFile(const std::filesystem::path& path);

// Debian's interpreter, which writes other methods' files in tests (np.save,
// pickle.dump): `python3` on PATH may be a pyenv without NumPy.
inline constexpr char kPython[] = "/usr/bin/python3";
// Whether kPython imports numpy (Debian's python3-numpy, scripts/setup.sh).
bool HaveNumpy();

}  // namespace gd::testing

// Skips the current test when kPython has no NumPy to write its files.
#define GD_REQUIRE_NUMPY()                                                          \
  do {                                                                              \
    if (!::gd::testing::HaveNumpy())                                                \
      GTEST_SKIP() << "needs /usr/bin/python3 with numpy (Debian's python3-numpy, " \
                      "scripts/setup.sh) to write the files";                       \
  } while (0)

// Skips the current test, with a message naming the folder, when shared data is absent.
#define GD_REQUIRE_SHARED_DATA()                                                 \
  do {                                                                           \
    if (::gd::testing::SharedDataDir().empty())                                  \
      GTEST_SKIP() << "needs ../shared/data beside the checkout (" GD_SHARED_DIR \
                      "/data); not found";                                       \
  } while (0)
