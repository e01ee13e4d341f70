#pragma once

#include <filesystem>
#include <string>

namespace gd::assets {

// The whole file as bytes. Throws gd::InputError naming the file when it cannot be read.
std::string ReadFileBytes(const std::filesystem::path& path);

}  // namespace gd::assets
