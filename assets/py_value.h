#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace gd::assets {

struct NdArray;

// A value read from a Python pickle or a .npy file: None, bool, int, float,
// str, bytes, list, tuple, dict or NumPy array. Values are immutable and share
// their contents, so copies are cheap (a pointer for anything but a number).
// Sets and frozensets arrive as lists, bytearrays as bytes, OrderedDicts as
// dicts, and NumPy scalars (np.float64 and friends) as 0-d arrays.
//
// The As*/Items/Entries/At accessors throw gd::InputError naming the expected
// and the found type; callers that know the file add it to the message.
class PyValue {
 public:
  enum class Kind { kNone, kBool, kInt, kFloat, kStr, kBytes, kList, kTuple, kDict, kNdArray };
  using DictEntries = std::vector<std::pair<PyValue, PyValue>>;

  PyValue() = default;  // None
  static PyValue Bool(bool value);
  static PyValue Int(int64_t value);
  static PyValue Float(double value);
  static PyValue Str(std::string utf8);
  static PyValue Bytes(std::string bytes);
  static PyValue List(std::vector<PyValue> items);
  static PyValue Tuple(std::vector<PyValue> items);
  static PyValue Dict(DictEntries entries);  // in insertion order
  static PyValue Array(NdArray array);

  Kind kind() const { return kind_; }
  bool IsNone() const { return kind_ == Kind::kNone; }

  // bool, or a one-element NumPy bool array.
  bool AsBool() const;
  // int or bool, or a one-element NumPy integer or bool array.
  int64_t AsInt() const;
  // int, float or bool, or a one-element numeric NumPy array (numpy scalars).
  double AsDouble() const;
  const std::string& AsString() const;  // str, as UTF-8
  const std::string& AsBytes() const;
  const std::vector<PyValue>& Items() const;  // list or tuple elements
  const DictEntries& Entries() const;
  const NdArray& AsNdArray() const;

  // The value under a str key of a dict, or nullptr when absent. Throws when
  // this is not a dict.
  const PyValue* Find(std::string_view key) const;
  // As Find, but a missing key throws an error naming it.
  const PyValue& At(std::string_view key) const;

  // The Python type name: "NoneType", "float", "dict", "ndarray", ...
  const char* TypeName() const;
  // A short Python-like repr for error messages; long containers are elided.
  std::string DebugString() const;

 private:
  using Storage =
      std::variant<std::monostate, bool, int64_t, double, std::shared_ptr<const std::string>,
                   std::shared_ptr<const std::vector<PyValue>>, std::shared_ptr<const DictEntries>,
                   std::shared_ptr<const NdArray>>;
  PyValue(Kind kind, Storage storage) : kind_(kind), storage_(std::move(storage)) {}
  [[noreturn]] void ThrowWrongType(const char* expected) const;
  void AppendRepr(std::string& out, int depth) const;

  Kind kind_ = Kind::kNone;
  Storage storage_;
};

// A NumPy array. Numeric arrays keep their raw bytes in memory order
// (fortran_order says which); object arrays ("|O") keep their elements.
struct NdArray {
  std::string dtype;             // normalised descr: "<f8", ">i4", "|u1", "|b1", "|O"
  std::vector<int64_t> shape;    // empty for a 0-d array
  bool fortran_order = false;    // memory order of `data`
  std::string data;              // numeric dtypes: size() * ItemSize() bytes
  std::vector<PyValue> objects;  // "|O": size() elements in C (row-major) order

  bool IsObject() const { return dtype == "|O"; }
  // Bytes per element of a numeric dtype (0 for "|O").
  int ItemSize() const;
  // The number of elements: the product of the shape (1 for 0-d).
  int64_t size() const;
  // Every element as a double, in C (row-major) order whatever the memory
  // order, byte order and numeric dtype; object elements go through
  // PyValue::AsDouble. Throws gd::InputError when `data` does not match the
  // shape or an object element is not a number.
  std::vector<double> ToDoubles() const;
  // The shape as Python prints it: "()", "(246,)", "(2, 3)".
  std::string ShapeString() const;
};

// The normalised form of a NumPy type string such as "<f8", "f8" (native
// order), "=i4", "u1" or "O8": byte-order char then kind and size, with "|"
// for one-byte types and objects. nullopt for what NdArray does not hold
// (structured, string, complex, datetime types; impossible sizes).
std::optional<std::string> NormaliseDescr(std::string_view descr);

}  // namespace gd::assets
