#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "assets/py_value.h"

namespace gd::assets {

// Reads a NumPy .npy file, format 1.0, 2.0 or 3.0: numeric arrays of the
// dtypes NdArray holds (bool, integers, floats, either byte order, C or
// Fortran order, 0-d to any rank), and object arrays ("|O"), whose pickled
// elements go through Unpickle, so only plain data and NumPy values load.
// Throws gd::InputError "<file>: byte <n>: ..." when the file cannot be read
// or is truncated or malformed.
NdArray ReadNpy(const std::filesystem::path& path);

// As ReadNpy, for the bytes of a file; `source_name` starts the messages.
NdArray ParseNpy(std::string_view bytes, const std::string& source_name);

}  // namespace gd::assets
