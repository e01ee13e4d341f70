#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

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

// The bytes np.save writes for a C-order array: format 1.0, the header dict
// with NumPy's spare room for growing the first axis, padded with spaces and
// a '\n' to a multiple of 64 bytes, then `data`, size() * item size bytes in
// the byte order `dtype` names ("<f8", "<f4", "|u1": any numeric descr
// NormaliseDescr accepts). Throws gd::InputError for an object or unknown
// dtype, a negative dimension, or a header past format 1.0's 65535 bytes.
std::string EncodeNpy(const std::string& dtype, const std::vector<int64_t>& shape,
                      const void* data);

}  // namespace gd::assets
