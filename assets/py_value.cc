#include "assets/py_value.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <bit>
#include <cmath>
#include <limits>

#include "assets/error.h"

namespace gd::assets {
namespace {

constexpr char kNativeOrder = std::endian::native == std::endian::little ? '<' : '>';

// Assembles an element's bytes into an integer according to the descr's byte
// order, so decoding does not depend on the host's order.
uint64_t LoadBits(const char* p, int size, bool big_endian) {
  uint64_t bits = 0;
  for (int i = 0; i < size; ++i) {
    const auto byte = static_cast<unsigned char>(p[big_endian ? size - 1 - i : i]);
    bits |= static_cast<uint64_t>(byte) << (8 * i);
  }
  return bits;
}

int64_t SignExtend(uint64_t bits, int size) {
  const int shift = 64 - 8 * size;
  return static_cast<int64_t>(bits << shift) >> shift;
}

double HalfToDouble(uint16_t h) {
  const int exponent = (h >> 10) & 0x1f;
  const int mantissa = h & 0x3ff;
  double magnitude;
  if (exponent == 0) {
    magnitude = std::ldexp(mantissa, -24);
  } else if (exponent == 31) {
    magnitude = mantissa != 0 ? std::numeric_limits<double>::quiet_NaN()
                              : std::numeric_limits<double>::infinity();
  } else {
    magnitude = std::ldexp(mantissa + 1024, exponent - 25);
  }
  return (h & 0x8000) != 0 ? -magnitude : magnitude;
}

// Decodes one element of a numeric array whose dtype passed CheckedItemSize.
double DecodeDouble(const NdArray& array, int size, const char* p) {
  const uint64_t bits = LoadBits(p, size, array.dtype[0] == '>');
  switch (array.dtype[1]) {
    case 'b':
      return bits != 0 ? 1.0 : 0.0;
    case 'i':
      return static_cast<double>(SignExtend(bits, size));
    case 'u':
      return static_cast<double>(bits);
    default:  // 'f'
      if (size == 2) return HalfToDouble(static_cast<uint16_t>(bits));
      if (size == 4) return std::bit_cast<float>(static_cast<uint32_t>(bits));
      return std::bit_cast<double>(bits);
  }
}

// The item size of a numeric array after checking that its dtype is one
// NormaliseDescr produces and that `data` holds exactly size() elements.
int CheckedItemSize(const NdArray& array) {
  const int size = array.ItemSize();
  if (size == 0 || NormaliseDescr(array.dtype) != array.dtype) {
    throw InputError(fmt::format("unsupported array dtype '{}'", array.dtype));
  }
  const int64_t count = array.size();
  if (static_cast<uint64_t>(count) * size != array.data.size()) {
    throw InputError(fmt::format("{} array of shape {} needs {} bytes, has {}", array.dtype,
                                 array.ShapeString(), count * size, array.data.size()));
  }
  return size;
}

}  // namespace

PyValue PyValue::Bool(bool value) { return PyValue(Kind::kBool, value); }
PyValue PyValue::Int(int64_t value) { return PyValue(Kind::kInt, value); }
PyValue PyValue::Float(double value) { return PyValue(Kind::kFloat, value); }
PyValue PyValue::Str(std::string utf8) {
  return PyValue(Kind::kStr, std::make_shared<const std::string>(std::move(utf8)));
}
PyValue PyValue::Bytes(std::string bytes) {
  return PyValue(Kind::kBytes, std::make_shared<const std::string>(std::move(bytes)));
}
PyValue PyValue::List(std::vector<PyValue> items) {
  return PyValue(Kind::kList, std::make_shared<const std::vector<PyValue>>(std::move(items)));
}
PyValue PyValue::Tuple(std::vector<PyValue> items) {
  return PyValue(Kind::kTuple, std::make_shared<const std::vector<PyValue>>(std::move(items)));
}
PyValue PyValue::Dict(DictEntries entries) {
  return PyValue(Kind::kDict, std::make_shared<const DictEntries>(std::move(entries)));
}
PyValue PyValue::Array(NdArray array) {
  return PyValue(Kind::kNdArray, std::make_shared<const NdArray>(std::move(array)));
}

bool PyValue::AsBool() const {
  if (kind_ == Kind::kBool) return std::get<bool>(storage_);
  if (kind_ == Kind::kNdArray) {
    const NdArray& array = AsNdArray();
    if (array.dtype == "|b1" && array.size() == 1) {
      CheckedItemSize(array);
      return array.data[0] != 0;
    }
  }
  ThrowWrongType("bool");
}

int64_t PyValue::AsInt() const {
  if (kind_ == Kind::kInt) return std::get<int64_t>(storage_);
  if (kind_ == Kind::kBool) return std::get<bool>(storage_) ? 1 : 0;
  if (kind_ == Kind::kNdArray) {
    const NdArray& array = AsNdArray();
    const char type = array.dtype.size() > 1 ? array.dtype[1] : 0;
    if ((type == 'b' || type == 'i' || type == 'u') && array.size() == 1) {
      const int size = CheckedItemSize(array);
      const uint64_t bits = LoadBits(array.data.data(), size, array.dtype[0] == '>');
      if (type != 'u') return type == 'b' ? bits != 0 : SignExtend(bits, size);
      if (bits <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        return static_cast<int64_t>(bits);
      }
    }
  }
  ThrowWrongType("int");
}

double PyValue::AsDouble() const {
  switch (kind_) {
    case Kind::kFloat:
      return std::get<double>(storage_);
    case Kind::kInt:
      return static_cast<double>(std::get<int64_t>(storage_));
    case Kind::kBool:
      return std::get<bool>(storage_) ? 1.0 : 0.0;
    case Kind::kNdArray: {
      const NdArray& array = AsNdArray();
      if (!array.IsObject() && array.size() == 1) {
        return DecodeDouble(array, CheckedItemSize(array), array.data.data());
      }
      break;
    }
    default:
      break;
  }
  ThrowWrongType("a number");
}

const std::string& PyValue::AsString() const {
  if (kind_ != Kind::kStr) ThrowWrongType("str");
  return *std::get<std::shared_ptr<const std::string>>(storage_);
}

const std::string& PyValue::AsBytes() const {
  if (kind_ != Kind::kBytes) ThrowWrongType("bytes");
  return *std::get<std::shared_ptr<const std::string>>(storage_);
}

const std::vector<PyValue>& PyValue::Items() const {
  if (kind_ != Kind::kList && kind_ != Kind::kTuple) ThrowWrongType("list or tuple");
  return *std::get<std::shared_ptr<const std::vector<PyValue>>>(storage_);
}

const PyValue::DictEntries& PyValue::Entries() const {
  if (kind_ != Kind::kDict) ThrowWrongType("dict");
  return *std::get<std::shared_ptr<const DictEntries>>(storage_);
}

const NdArray& PyValue::AsNdArray() const {
  if (kind_ != Kind::kNdArray) ThrowWrongType("ndarray");
  return *std::get<std::shared_ptr<const NdArray>>(storage_);
}

const PyValue* PyValue::Find(std::string_view key) const {
  for (const auto& [k, v] : Entries()) {
    if (k.kind_ == Kind::kStr && k.AsString() == key) return &v;
  }
  return nullptr;
}

const PyValue& PyValue::At(std::string_view key) const {
  const PyValue* value = Find(key);
  if (value == nullptr) throw InputError(fmt::format("missing key '{}' in {}", key, DebugString()));
  return *value;
}

const char* PyValue::TypeName() const {
  switch (kind_) {
    case Kind::kNone:
      return "NoneType";
    case Kind::kBool:
      return "bool";
    case Kind::kInt:
      return "int";
    case Kind::kFloat:
      return "float";
    case Kind::kStr:
      return "str";
    case Kind::kBytes:
      return "bytes";
    case Kind::kList:
      return "list";
    case Kind::kTuple:
      return "tuple";
    case Kind::kDict:
      return "dict";
    case Kind::kNdArray:
      return "ndarray";
  }
  return "?";
}

std::string PyValue::DebugString() const {
  std::string out;
  AppendRepr(out, 0);
  return out;
}

void PyValue::ThrowWrongType(const char* expected) const {
  throw InputError(fmt::format("expected {}, found {} {}", expected, TypeName(), DebugString()));
}

void PyValue::AppendRepr(std::string& out, int depth) const {
  // Enough to recognise a value in an error message, short enough for one line.
  constexpr size_t kMaxItems = 3;
  constexpr size_t kMaxChars = 40;
  constexpr int kMaxDepth = 2;
  switch (kind_) {
    case Kind::kNone:
      out += "None";
      return;
    case Kind::kBool:
      out += AsBool() ? "True" : "False";
      return;
    case Kind::kInt:
      out += std::to_string(AsInt());
      return;
    case Kind::kFloat:
      out += fmt::format("{}", AsDouble());
      return;
    case Kind::kStr:
    case Kind::kBytes: {
      const std::string& text = *std::get<std::shared_ptr<const std::string>>(storage_);
      out += fmt::format("{}'{}{}'", kind_ == Kind::kBytes ? "b" : "", text.substr(0, kMaxChars),
                         text.size() > kMaxChars ? "..." : "");
      return;
    }
    case Kind::kNdArray: {
      const NdArray& array = AsNdArray();
      out += fmt::format("ndarray({} {}", array.dtype, array.ShapeString());
      if (array.size() == 1 && !array.IsObject()) {
        try {
          out += fmt::format(" {}", AsDouble());
        } catch (const InputError&) {
          out += " ?";  // inconsistent data; the repr must not throw
        }
      }
      out += ")";
      return;
    }
    case Kind::kList:
    case Kind::kTuple:
    case Kind::kDict:
      break;
  }
  const bool is_dict = kind_ == Kind::kDict;
  const size_t count = is_dict ? Entries().size() : Items().size();
  out += is_dict ? '{' : kind_ == Kind::kList ? '[' : '(';
  if (depth >= kMaxDepth && count > 0) {
    out += fmt::format("...{} items", count);
  } else {
    for (size_t i = 0; i < count && i < kMaxItems; ++i) {
      if (i > 0) out += ", ";
      if (is_dict) {
        Entries()[i].first.AppendRepr(out, depth + 1);
        out += ": ";
        Entries()[i].second.AppendRepr(out, depth + 1);
      } else {
        Items()[i].AppendRepr(out, depth + 1);
      }
    }
    if (count > kMaxItems) out += fmt::format(", ...{} more", count - kMaxItems);
    if (kind_ == Kind::kTuple && count == 1) out += ',';
  }
  out += is_dict ? '}' : kind_ == Kind::kList ? ']' : ')';
}

int NdArray::ItemSize() const {
  return dtype.size() == 3 && dtype[2] >= '1' && dtype[2] <= '8' ? dtype[2] - '0' : 0;
}

int64_t NdArray::size() const {
  // Unsigned, so that a hand-made absurd shape wraps (and fails the size
  // checks) instead of overflowing.
  uint64_t count = 1;
  for (int64_t dim : shape) count *= static_cast<uint64_t>(dim);
  return static_cast<int64_t>(count);
}

std::vector<double> NdArray::ToDoubles() const {
  const int64_t count = size();
  std::vector<double> out;
  if (IsObject()) {
    if (objects.size() != static_cast<uint64_t>(count)) {
      throw InputError(
          fmt::format("object array of shape {} has {} elements", ShapeString(), objects.size()));
    }
    out.reserve(objects.size());
    for (const PyValue& object : objects) out.push_back(object.AsDouble());
    return out;
  }
  const int item_size = CheckedItemSize(*this);
  out.resize(static_cast<size_t>(count));
  if (!fortran_order || shape.size() < 2) {
    for (int64_t i = 0; i < count; ++i) {
      out[i] = DecodeDouble(*this, item_size, data.data() + i * item_size);
    }
    return out;
  }
  // Walk memory (first index fastest) and scatter to C positions.
  const size_t ndim = shape.size();
  std::vector<int64_t> c_stride(ndim, 1);
  for (size_t k = ndim - 1; k > 0; --k) c_stride[k - 1] = c_stride[k] * shape[k];
  std::vector<int64_t> index(ndim, 0);
  int64_t c_offset = 0;
  for (int64_t m = 0; m < count; ++m) {
    out[c_offset] = DecodeDouble(*this, item_size, data.data() + m * item_size);
    for (size_t k = 0; k < ndim; ++k) {
      c_offset += c_stride[k];
      if (++index[k] < shape[k]) break;
      c_offset -= shape[k] * c_stride[k];
      index[k] = 0;
    }
  }
  return out;
}

std::string NdArray::ShapeString() const {
  if (shape.size() == 1) return fmt::format("({},)", shape[0]);
  return fmt::format("({})", fmt::join(shape, ", "));
}

std::optional<std::string> NormaliseDescr(std::string_view descr) {
  char order = '=';
  if (!descr.empty() && std::string_view("<>|=").find(descr[0]) != std::string_view::npos) {
    order = descr[0];
    descr.remove_prefix(1);
  }
  if (descr == "O" || descr == "O4" || descr == "O8") return "|O";
  if (descr == "?") descr = "b1";
  if (descr.size() != 2) return std::nullopt;
  const char kind = descr[0];
  const char size = descr[1];
  const bool valid = (kind == 'b' && size == '1') ||
                     ((kind == 'i' || kind == 'u') &&
                      std::string_view("1248").find(size) != std::string_view::npos) ||
                     (kind == 'f' && std::string_view("248").find(size) != std::string_view::npos);
  if (!valid) return std::nullopt;
  if (size == '1') order = '|';
  if (order == '=' || order == '|') order = size == '1' ? '|' : kNativeOrder;
  return std::string{order, kind, size};
}

}  // namespace gd::assets
