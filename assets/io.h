#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace gd::assets {

// The whole file as bytes. Throws gd::InputError naming the file when it cannot be read.
std::string ReadFileBytes(const std::filesystem::path& path);

// A JSON file, strictly: throws gd::InputError naming the file for what
// cannot be read, malformed JSON, and a key given twice in one object (which
// nlohmann::json would silently take the last of).
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace gd::assets
