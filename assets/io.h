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

// Whether `j` is an object whose "schema" is the number `version`. (Not
// j.value("schema", 0), which throws a type error on "schema": "1".)
bool HasSchema(const nlohmann::json& j, int version);

}  // namespace gd::assets
