#pragma once

// What the fuzz targets share: readers that take a path get the input as a
// file, and the errors a reader may raise for bad bytes are swallowed (a
// crash, a sanitizer report, a leak or a hang is what the fuzzer finds).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "assets/error.h"

namespace gd::fuzz {

// A per-process scratch folder, made once.
inline const std::filesystem::path& Scratch() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("gd-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = Scratch() / name;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), size);
  return path;
}

inline std::string_view Bytes(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Runs `read`, swallowing each of the Errors.
template <typename Error, typename... Rest, typename F>
void Catching(F&& read) {
  try {
    if constexpr (sizeof...(Rest) == 0) {
      read();
    } else {
      Catching<Rest...>(read);
    }
  } catch (const Error&) {
  }
}

// gd::InputError (and the Errors named, for readers outside assets) is a
// reader's proper answer to bad bytes.
template <typename... Errors, typename F>
void Expecting(F&& read) {
  Catching<InputError, Errors...>(read);
}

}  // namespace gd::fuzz
