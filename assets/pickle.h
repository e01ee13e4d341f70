#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "assets/py_value.h"

namespace gd::assets {

// Reads a Python pickle (protocols 2 to 5, as pickle.dumps and np.save write
// them) as data, executing nothing. The only globals accepted are those that
// rebuild NumPy arrays, dtypes and scalars (numpy.core/_core.multiarray.
// _reconstruct and .scalar, numpy.core/_core.numeric._frombuffer,
// numpy.ndarray, numpy.dtype), protocol-2 bytes (_codecs.encode,
// builtins.bytes), builtins.set/frozenset/bytearray and
// collections.OrderedDict; each is turned into the PyValue it would build.
// Any other global, a malformed or truncated stream, nesting deeper than 1000
// or data after STOP throws gd::InputError "<source_name>: byte <n>: ...".
// Byte offsets count from `base_offset`, the stream's position in its file.
PyValue Unpickle(std::string_view bytes, const std::string& source_name, size_t base_offset = 0);

// Writes plain data as pickle.dumps(value, protocol=2) does for the same
// objects (every str, list, tuple and dict memoised, none shared): None, bool,
// int, float, str, list, tuple and dict, so that small Python-side files
// (TaskGrasp's misc.pkl) can be generated. Bytes and NumPy arrays, which
// protocol 2 writes through globals, throw gd::InputError naming the type.
std::string EncodePickle(const PyValue& value);

}  // namespace gd::assets
