#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "assets/py_value.h"

namespace gd::assets {

// NumPy's .npz: a zip archive with one .npy member per array, named
// "<key>.npy" (np.savez stores them, np.savez_compressed deflates them; both
// read here, through libzip). Video-Depth-Anything writes its depths so
// (key "depths", float32 T×H×W).
//
// The most bytes one member may hold once inflated: 4 GiB (a 600-frame
// float32 depth video at 1280×720 is 2.2 GB).
inline constexpr uint64_t kMaxNpzMemberBytes = uint64_t{4} << 30;

// Every array, by key (the member name without ".npy"). Throws
// gd::InputError naming the file, and the member where one is malformed or
// declares more bytes than its compressed size can hold or the ceiling allows.
std::map<std::string, NdArray> ReadNpz(const std::filesystem::path& path);

// One array; the InputError for a missing key lists the keys there are.
NdArray ReadNpzArray(const std::filesystem::path& path, const std::string& key);

// Writes an archive of (key, .npy bytes) members, deflated when `compress`
// (np.savez_compressed), else stored (np.savez). Throws gd::InputError
// naming the path when it cannot be written.
void WriteNpz(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, std::string>>& npy_members, bool compress);

}  // namespace gd::assets
