#include "assets/pickle.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <utility>
#include <vector>

#include "assets/error.h"

namespace gd::assets {
namespace {

constexpr int kMaxDepth = 1000;
constexpr unsigned kHighestProtocol = 5;

// The globals a stream may name. None is ever called: each is a recipe that
// Unpickler::Call rebuilds as data.
enum class Global {
  kReconstruct,
  kNdarray,
  kDtype,
  kScalar,
  kFromBuffer,
  kEncode,
  kSet,
  kBytearray,
  kBytes,
  kOrderedDict
};

struct AllowedGlobal {
  std::string_view module;
  std::string_view name;
  Global global;
};

constexpr AllowedGlobal kAllowedGlobals[] = {
    {"numpy.core.multiarray", "_reconstruct", Global::kReconstruct},
    {"numpy._core.multiarray", "_reconstruct", Global::kReconstruct},  // NumPy 2
    {"numpy.core.multiarray", "scalar", Global::kScalar},
    {"numpy._core.multiarray", "scalar", Global::kScalar},
    {"numpy.core.numeric", "_frombuffer", Global::kFromBuffer},  // arrays in protocol 5
    {"numpy._core.numeric", "_frombuffer", Global::kFromBuffer},
    {"numpy", "ndarray", Global::kNdarray},
    {"numpy", "dtype", Global::kDtype},
    {"_codecs", "encode", Global::kEncode},  // bytes in protocol 2
    {"builtins", "bytes", Global::kBytes},   // empty bytes in protocol 2
    {"builtins", "bytearray", Global::kBytearray},
    {"builtins", "set", Global::kSet},
    {"builtins", "frozenset", Global::kSet},
    {"collections", "OrderedDict", Global::kOrderedDict},
};

// Thrown by Unpickler::Fail, already located; any other InputError (from a
// PyValue accessor) gets the current opcode's offset added.
class LocatedError : public InputError {
 public:
  using InputError::InputError;
};

enum class NodeType { kValue, kList, kSet, kTuple, kDict, kGlobal, kDtype, kArray };

// An object on the pickle machine's stack or in its memo. Containers refer to
// their elements by node index so that, as in Python, a memo entry and the
// stack share one object and later APPENDs and BUILDs show through both.
struct Node {
  NodeType type = NodeType::kValue;
  size_t offset = 0;               // of the opcode that made it, for messages
  PyValue value;                   // kValue: anything without mutable parts
  std::vector<size_t> items;       // elements; kDict: keys and values alternate; kArray: objects
  Global global{};                 // kGlobal
  std::string descr;               // kDtype: normalised
  std::unique_ptr<NdArray> array;  // kArray: dtype empty until BUILD; objects live in items
};

unsigned char Byte(char c) { return static_cast<unsigned char>(c); }

// The code point at s[i], advancing i, or -1 for malformed UTF-8. Surrogates
// pass: CPython pickles str with 'surrogatepass'.
int32_t NextCodePoint(std::string_view s, size_t& i) {
  const unsigned char lead = Byte(s[i++]);
  if (lead < 0x80) return lead;
  int extra;
  int32_t code_point;
  if (lead >= 0xc2 && lead <= 0xdf) {
    extra = 1, code_point = lead & 0x1f;
  } else if (lead >= 0xe0 && lead <= 0xef) {
    extra = 2, code_point = lead & 0x0f;
  } else if (lead >= 0xf0 && lead <= 0xf4) {
    extra = 3, code_point = lead & 0x07;
  } else {
    return -1;
  }
  if (s.size() - i < static_cast<size_t>(extra)) return -1;
  for (int k = 0; k < extra; ++k) {
    const unsigned char c = Byte(s[i++]);
    if ((c & 0xc0) != 0x80) return -1;
    code_point = (code_point << 6) | (c & 0x3f);
  }
  constexpr int32_t kSmallest[] = {0, 0x80, 0x800, 0x10000};  // shorter forms are overlong
  return code_point >= kSmallest[extra] && code_point <= 0x10ffff ? code_point : -1;
}

class Unpickler {
 public:
  Unpickler(std::string_view bytes, const std::string& source_name, size_t base_offset)
      : bytes_(bytes), source_name_(source_name), base_offset_(base_offset) {}

  PyValue Run() {
    try {
      while (!Step()) {
      }
    } catch (const LocatedError&) {
      throw;
    } catch (const InputError& e) {
      Fail(e.what());
    }
    return Finish();
  }

 private:
  [[noreturn]] void Fail(size_t at, const std::string& message) const {
    throw LocatedError(fmt::format("{}: byte {}: {}", source_name_, base_offset_ + at, message));
  }
  [[noreturn]] void Fail(const std::string& message) const { Fail(op_, message); }

  // --- reading arguments; every read is checked against the end.
  std::string_view Take(uint64_t n) {
    if (n > bytes_.size() - pos_) {
      Fail(fmt::format("truncated: the argument needs {} bytes, {} left", n, bytes_.size() - pos_));
    }
    const std::string_view out = bytes_.substr(pos_, n);
    pos_ += n;
    return out;
  }
  uint64_t TakeUint(int n) {
    const std::string_view s = Take(n);
    uint64_t value = 0;
    for (int i = 0; i < n; ++i) value |= static_cast<uint64_t>(Byte(s[i])) << (8 * i);
    return value;
  }
  std::string_view TakeLine() {
    const size_t end = bytes_.find('\n', pos_);
    if (end == std::string_view::npos) Fail("truncated: the argument line has no end");
    const std::string_view line = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return line;
  }
  uint64_t TakeDecimalLine() {
    const std::string_view line = TakeLine();
    if (line.empty() || line.size() > 18 ||
        !std::all_of(line.begin(), line.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      Fail(fmt::format("expected a memo index, found '{}'", line.substr(0, 20)));
    }
    return std::stoull(std::string(line));
  }
  // A little-endian two's complement integer of n bytes (LONG1, LONG4).
  int64_t TakeLong(uint64_t n) {
    const std::string_view s = Take(n);
    if (n == 0) return 0;
    const bool negative = (Byte(s[n - 1]) & 0x80) != 0;
    const unsigned char fill = negative ? 0xff : 0;
    bool fits = n <= 8 || ((Byte(s[7]) & 0x80) != 0) == negative;
    for (size_t i = 8; i < n && fits; ++i) fits = Byte(s[i]) == fill;
    if (!fits) Fail(fmt::format("integer of {} bytes does not fit in 64 bits", n));
    uint64_t bits = negative ? ~uint64_t{0} : 0;
    for (size_t i = 0; i < std::min<uint64_t>(n, 8); ++i) {
      bits = (bits & ~(uint64_t{0xff} << (8 * i))) | static_cast<uint64_t>(Byte(s[i])) << (8 * i);
    }
    return static_cast<int64_t>(bits);
  }
  std::string TakeUtf8(uint64_t n) {
    const std::string_view s = Take(n);
    for (size_t i = 0; i < s.size();) {
      if (NextCodePoint(s, i) < 0) Fail("str is not valid UTF-8");
    }
    return std::string(s);
  }

  // --- the stack, marks and nodes.
  size_t FrameBase() const { return marks_.empty() ? 0 : marks_.back(); }
  size_t Top() const {
    if (stack_.size() <= FrameBase()) Fail("stack underflow");
    return stack_.back();
  }
  size_t Pop() {
    const size_t top = Top();
    stack_.pop_back();
    return top;
  }
  std::vector<size_t> PopN(size_t n) {
    if (stack_.size() - FrameBase() < n) Fail("stack underflow");
    std::vector<size_t> items(stack_.end() - n, stack_.end());
    stack_.resize(stack_.size() - n);
    return items;
  }
  std::vector<size_t> PopMark() {
    if (marks_.empty()) Fail("no MARK to pop to");
    std::vector<size_t> items(stack_.begin() + marks_.back(), stack_.end());
    stack_.resize(marks_.back());
    marks_.pop_back();
    return items;
  }
  size_t NewNode(NodeType type, std::vector<size_t> items = {}) {
    Node& node = nodes_.emplace_back();
    node.type = type;
    node.offset = op_;
    node.items = std::move(items);
    return nodes_.size() - 1;
  }
  size_t NewValue(PyValue value) {
    const size_t id = NewNode(NodeType::kValue);
    nodes_[id].value = std::move(value);
    return id;
  }
  static const char* TypeName(NodeType type) {
    switch (type) {
      case NodeType::kValue:
        return "plain value";
      case NodeType::kList:
        return "list";
      case NodeType::kSet:
        return "set";
      case NodeType::kTuple:
        return "tuple";
      case NodeType::kDict:
        return "dict";
      case NodeType::kGlobal:
        return "global";
      case NodeType::kDtype:
        return "numpy.dtype";
      case NodeType::kArray:
        return "numpy.ndarray";
    }
    return "?";
  }
  static const char* TypeName(const Node& node) {
    return node.type == NodeType::kValue ? node.value.TypeName() : TypeName(node.type);
  }
  Node& Expect(size_t id, NodeType type) {
    Node& node = nodes_[id];
    if (node.type != type) {
      Fail(fmt::format("expected {}, found {}", TypeName(type), TypeName(node)));
    }
    return node;
  }
  // The node's value; its accessors throw, and Run locates their messages.
  const PyValue& Leaf(size_t id) {
    const Node& node = nodes_[id];
    if (node.type != NodeType::kValue) {
      Fail(fmt::format("expected a plain value, found {}", TypeName(node)));
    }
    return node.value;
  }
  const std::string& Dtype(size_t id) { return Expect(id, NodeType::kDtype).descr; }
  void Memoize(uint64_t index) { memo_[index] = Top(); }
  void Recall(uint64_t index) {
    const auto it = memo_.find(index);
    if (it == memo_.end()) Fail(fmt::format("memo index {} was never stored", index));
    stack_.push_back(it->second);
  }
  void PushGlobal(std::string_view module, std::string_view name) {
    // Protocol 2 names Python 3's builtins by their Python 2 module.
    const std::string_view canonical = module == "__builtin__" ? "builtins" : module;
    for (const AllowedGlobal& allowed : kAllowedGlobals) {
      if (allowed.module == canonical && allowed.name == name) {
        const size_t id = NewNode(NodeType::kGlobal);
        nodes_[id].global = allowed.global;
        stack_.push_back(id);
        return;
      }
    }
    Fail(fmt::format(
        "refusing to load global '{}.{}' (only NumPy arrays and plain containers are allowed)",
        module.substr(0, 200), name.substr(0, 200)));
  }

  // --- NumPy reconstruction.
  std::vector<int64_t> Shape(size_t id) {
    std::vector<int64_t> shape;
    for (size_t dim : Expect(id, NodeType::kTuple).items) {
      shape.push_back(Leaf(dim).AsInt());
      if (shape.back() < 0) Fail(fmt::format("negative array dimension {}", shape.back()));
    }
    return shape;
  }
  // The element count, which must also fit `limit`, the most any payload can hold.
  int64_t ElementCount(const std::vector<int64_t>& shape, uint64_t limit) {
    uint64_t count = 1;
    for (int64_t dim : shape) {
      const auto size = static_cast<uint64_t>(dim);
      count = size != 0 && count > limit / size ? limit + 1 : count * size;
    }
    return count > limit ? -1 : static_cast<int64_t>(count);
  }
  NdArray NumericArray(const std::string& descr, std::vector<int64_t> shape, bool fortran_order,
                       std::string data) {
    NdArray array{descr, std::move(shape), fortran_order, std::move(data), {}};
    if (array.IsObject()) Fail("an object array needs a list of elements, found bytes");
    const uint64_t item_size = array.ItemSize();
    const int64_t count = ElementCount(array.shape, array.data.size());
    if (count < 0 || count * item_size != array.data.size()) {
      Fail(fmt::format("{} array of shape {} needs {} bytes, found {}", descr, array.ShapeString(),
                       count < 0 ? std::string("too many") : std::to_string(count * item_size),
                       array.data.size()));
    }
    return array;
  }
  // An ndarray's __setstate__: ([version,] shape, dtype, is_fortran, data).
  void BuildArray(Node& node, const std::vector<size_t>& state) {
    if (state.size() != 4 && state.size() != 5) {
      Fail(fmt::format("ndarray state has {} fields", state.size()));
    }
    const size_t* field = state.data() + (state.size() - 4);
    std::vector<int64_t> shape = Shape(field[0]);
    const std::string& descr = Dtype(field[1]);
    const bool fortran_order = Leaf(field[2]).AsBool();
    if (descr != "|O") {
      *node.array = NumericArray(descr, std::move(shape), fortran_order, Leaf(field[3]).AsBytes());
      return;
    }
    NdArray array{descr, std::move(shape), fortran_order, {}, {}};
    std::vector<size_t> objects = Expect(field[3], NodeType::kList).items;
    if (ElementCount(array.shape, objects.size()) != static_cast<int64_t>(objects.size())) {
      Fail(fmt::format("object array of shape {} has {} elements", array.ShapeString(),
                       objects.size()));
    }
    *node.array = std::move(array);
    node.items = std::move(objects);
  }
  // A dtype's __setstate__: (version, byteorder, subarray, names, fields, ...).
  void BuildDtype(Node& node, const std::vector<size_t>& state) {
    if (state.size() < 5) Fail(fmt::format("numpy.dtype state has {} fields", state.size()));
    const auto is_none = [&](size_t id) {
      return nodes_[id].type == NodeType::kValue && nodes_[id].value.IsNone();
    };
    if (!is_none(state[2]) || !is_none(state[3])) {
      Fail("structured and subarray dtypes are not supported");
    }
    const std::optional<std::string> descr =
        NormaliseDescr(Leaf(state[1]).AsString() + node.descr.substr(1));
    if (!descr) {
      Fail(fmt::format("bad byte order '{}' for dtype {}", Leaf(state[1]).AsString(), node.descr));
    }
    node.descr = *descr;
  }
  void Build(size_t target, size_t state_id) {
    const std::vector<size_t>& state = Expect(state_id, NodeType::kTuple).items;
    Node& node = nodes_[target];
    if (node.type == NodeType::kArray) return BuildArray(node, state);
    if (node.type == NodeType::kDtype) return BuildDtype(node, state);
    Fail(fmt::format("BUILD on a {} is not supported", TypeName(node)));
  }

  // What calling (REDUCE, NEWOBJ) an allowed global would build.
  size_t Call(size_t callable, size_t args_id) {
    const Node& function = Expect(callable, NodeType::kGlobal);
    const Global global = function.global;
    const std::vector<size_t> args = Expect(args_id, NodeType::kTuple).items;  // nodes_ grows below
    const auto arity = [&](size_t least, size_t most) {
      if (args.size() < least || args.size() > most) {
        Fail(fmt::format("a NumPy or builtin constructor got {} arguments, expected {} to {}",
                         args.size(), least, most));
      }
    };
    switch (global) {
      case Global::kReconstruct: {
        arity(3, 3);
        const Node& cls = nodes_[args[0]];
        if (cls.type != NodeType::kGlobal || cls.global != Global::kNdarray) {
          Fail("_reconstruct may only build a numpy.ndarray");
        }
        const size_t id = NewNode(NodeType::kArray);
        nodes_[id].array = std::make_unique<NdArray>();
        return id;
      }
      case Global::kDtype: {
        arity(1, 3);
        const std::string& name = Leaf(args[0]).AsString();
        const std::optional<std::string> descr = NormaliseDescr(name);
        if (!descr) Fail(fmt::format("unsupported dtype '{}'", name));
        const size_t id = NewNode(NodeType::kDtype);
        nodes_[id].descr = *descr;
        return id;
      }
      case Global::kScalar:
        arity(2, 2);
        return NewValue(
            PyValue::Array(NumericArray(Dtype(args[0]), {}, false, Leaf(args[1]).AsBytes())));
      case Global::kFromBuffer: {
        arity(4, 4);
        const std::string& order = Leaf(args[3]).AsString();
        if (order != "C" && order != "F") Fail(fmt::format("unknown array order '{}'", order));
        return NewValue(PyValue::Array(
            NumericArray(Dtype(args[1]), Shape(args[2]), order == "F", Leaf(args[0]).AsBytes())));
      }
      case Global::kEncode: {
        arity(2, 2);
        const std::string& text = Leaf(args[0]).AsString();
        const std::string& encoding = Leaf(args[1]).AsString();
        if (encoding != "latin1" && encoding != "latin-1") {
          Fail(fmt::format("_codecs.encode to '{}' is not supported", encoding));
        }
        std::string bytes;
        for (size_t i = 0; i < text.size();) {
          const int32_t code_point = NextCodePoint(text, i);
          if (code_point > 0xff) Fail(fmt::format("U+{:04X} is not latin-1", code_point));
          bytes += static_cast<char>(code_point);
        }
        return NewValue(PyValue::Bytes(std::move(bytes)));
      }
      case Global::kBytes:
        arity(0, 0);
        return NewValue(PyValue::Bytes(""));
      case Global::kBytearray:
        arity(0, 1);
        return NewValue(PyValue::Bytes(args.empty() ? "" : Leaf(args[0]).AsBytes()));
      case Global::kSet: {
        arity(0, 1);
        if (args.empty()) return NewNode(NodeType::kSet);
        const Node& source = nodes_[args[0]];
        if (source.type != NodeType::kList && source.type != NodeType::kTuple &&
            source.type != NodeType::kSet) {
          Fail(fmt::format("set of a {}", TypeName(source)));
        }
        return NewNode(NodeType::kSet, source.items);
      }
      case Global::kOrderedDict:
        arity(0, 0);
        return NewNode(NodeType::kDict);
      case Global::kNdarray:
        break;
    }
    Fail("numpy.ndarray may only be rebuilt through _reconstruct");
  }

  // Executes one opcode; true at STOP.
  bool Step() {
    op_ = pos_;
    if (pos_ == bytes_.size()) Fail("truncated: the stream ends before STOP");
    const unsigned char code = Byte(bytes_[pos_++]);
    switch (code) {
      case 0x80: {  // PROTO
        const uint64_t version = TakeUint(1);
        if (version > kHighestProtocol) {
          Fail(fmt::format("unsupported pickle protocol {}", version));
        }
        break;
      }
      case 0x95: {  // FRAME: framing only groups opcodes; check the length and read on
        const uint64_t length = TakeUint(8);
        if (length > bytes_.size() - pos_) {
          Fail(fmt::format("truncated: frame of {} bytes, {} left", length, bytes_.size() - pos_));
        }
        break;
      }
      case '.':  // STOP
        return true;
      case '(':  // MARK
        marks_.push_back(stack_.size());
        break;
      case '0':  // POP: Python pops the mark itself when the frame above it is empty
        if (stack_.size() > FrameBase()) {
          stack_.pop_back();
        } else {
          PopMark();
        }
        break;
      case '1':  // POP_MARK
        PopMark();
        break;
      case '2':  // DUP
        stack_.push_back(Top());
        break;
      case 'N':  // NONE
        stack_.push_back(NewValue(PyValue()));
        break;
      case 0x88:  // NEWTRUE
        stack_.push_back(NewValue(PyValue::Bool(true)));
        break;
      case 0x89:  // NEWFALSE
        stack_.push_back(NewValue(PyValue::Bool(false)));
        break;
      case 'K':  // BININT1
        stack_.push_back(NewValue(PyValue::Int(static_cast<int64_t>(TakeUint(1)))));
        break;
      case 'M':  // BININT2
        stack_.push_back(NewValue(PyValue::Int(static_cast<int64_t>(TakeUint(2)))));
        break;
      case 'J':  // BININT
        stack_.push_back(NewValue(PyValue::Int(static_cast<int32_t>(TakeUint(4)))));
        break;
      case 0x8a:  // LONG1
        stack_.push_back(NewValue(PyValue::Int(TakeLong(TakeUint(1)))));
        break;
      case 0x8b: {  // LONG4
        const auto length = static_cast<int32_t>(TakeUint(4));
        if (length < 0) Fail("negative LONG4 length");
        stack_.push_back(NewValue(PyValue::Int(TakeLong(length))));
        break;
      }
      case 'G': {  // BINFLOAT, big-endian
        uint64_t bits = 0;
        for (char c : Take(8)) bits = bits << 8 | Byte(c);
        stack_.push_back(NewValue(PyValue::Float(std::bit_cast<double>(bits))));
        break;
      }
      case 0x8c:  // SHORT_BINUNICODE
        stack_.push_back(NewValue(PyValue::Str(TakeUtf8(TakeUint(1)))));
        break;
      case 'X':  // BINUNICODE
        stack_.push_back(NewValue(PyValue::Str(TakeUtf8(TakeUint(4)))));
        break;
      case 0x8d:  // BINUNICODE8
        stack_.push_back(NewValue(PyValue::Str(TakeUtf8(TakeUint(8)))));
        break;
      case 'C':  // SHORT_BINBYTES
        stack_.push_back(NewValue(PyValue::Bytes(std::string(Take(TakeUint(1))))));
        break;
      case 'B':  // BINBYTES
        stack_.push_back(NewValue(PyValue::Bytes(std::string(Take(TakeUint(4))))));
        break;
      case 0x8e:  // BINBYTES8
      case 0x96:  // BYTEARRAY8
        stack_.push_back(NewValue(PyValue::Bytes(std::string(Take(TakeUint(8))))));
        break;
      case ']':  // EMPTY_LIST
        stack_.push_back(NewNode(NodeType::kList));
        break;
      case ')':  // EMPTY_TUPLE
        stack_.push_back(NewNode(NodeType::kTuple));
        break;
      case '}':  // EMPTY_DICT
        stack_.push_back(NewNode(NodeType::kDict));
        break;
      case 0x8f:  // EMPTY_SET
        stack_.push_back(NewNode(NodeType::kSet));
        break;
      case 't':  // TUPLE
        stack_.push_back(NewNode(NodeType::kTuple, PopMark()));
        break;
      case 0x85:  // TUPLE1
      case 0x86:  // TUPLE2
      case 0x87:  // TUPLE3
        stack_.push_back(NewNode(NodeType::kTuple, PopN(code - 0x84)));
        break;
      case 0x91:  // FROZENSET
        stack_.push_back(NewNode(NodeType::kSet, PopMark()));
        break;
      case 'a': {  // APPEND
        const size_t value = Pop();
        Expect(Top(), NodeType::kList).items.push_back(value);
        break;
      }
      case 'e': {  // APPENDS
        const std::vector<size_t> values = PopMark();
        std::vector<size_t>& items = Expect(Top(), NodeType::kList).items;
        items.insert(items.end(), values.begin(), values.end());
        break;
      }
      case 0x90: {  // ADDITEMS
        const std::vector<size_t> values = PopMark();
        std::vector<size_t>& items = Expect(Top(), NodeType::kSet).items;
        items.insert(items.end(), values.begin(), values.end());
        break;
      }
      case 's': {  // SETITEM
        const std::vector<size_t> pair = PopN(2);
        std::vector<size_t>& items = Expect(Top(), NodeType::kDict).items;
        items.insert(items.end(), pair.begin(), pair.end());
        break;
      }
      case 'u': {  // SETITEMS
        const std::vector<size_t> pairs = PopMark();
        if (pairs.size() % 2 != 0) Fail("SETITEMS with an odd number of items");
        std::vector<size_t>& items = Expect(Top(), NodeType::kDict).items;
        items.insert(items.end(), pairs.begin(), pairs.end());
        break;
      }
      case 'p':  // PUT
        Memoize(TakeDecimalLine());
        break;
      case 'q':  // BINPUT
        Memoize(TakeUint(1));
        break;
      case 'r':  // LONG_BINPUT
        Memoize(TakeUint(4));
        break;
      case 0x94:  // MEMOIZE
        Memoize(memo_.size());
        break;
      case 'g':  // GET
        Recall(TakeDecimalLine());
        break;
      case 'h':  // BINGET
        Recall(TakeUint(1));
        break;
      case 'j':  // LONG_BINGET
        Recall(TakeUint(4));
        break;
      case 'c': {  // GLOBAL
        const std::string_view module = TakeLine();
        PushGlobal(module, TakeLine());
        break;
      }
      case 0x93: {  // STACK_GLOBAL
        const size_t name = Pop();
        const size_t module = Pop();
        PushGlobal(Leaf(module).AsString(), Leaf(name).AsString());
        break;
      }
      // NEWOBJ: for the allowed classes cls.__new__(cls, *args) builds what cls(*args) does.
      case 'R':     // REDUCE
      case 0x81: {  // NEWOBJ
        const size_t args = Pop();
        const size_t callable = Pop();
        stack_.push_back(Call(callable, args));
        break;
      }
      case 0x92: {  // NEWOBJ_EX
        const size_t kwargs = Pop();
        if (!Expect(kwargs, NodeType::kDict).items.empty()) {
          Fail("keyword arguments are not supported");
        }
        const size_t args = Pop();
        const size_t callable = Pop();
        stack_.push_back(Call(callable, args));
        break;
      }
      case 'b': {  // BUILD
        const size_t state = Pop();
        Build(Top(), state);
        break;
      }
      default:
        Fail(fmt::format("unsupported pickle opcode 0x{:02x}", code));
    }
    return false;
  }

  PyValue Finish() {
    if (!marks_.empty()) Fail("STOP inside a MARK");
    if (stack_.size() != 1) {
      Fail(fmt::format("STOP with {} objects on the stack, expected 1", stack_.size()));
    }
    if (pos_ != bytes_.size()) Fail(pos_, fmt::format("{} bytes after STOP", bytes_.size() - pos_));
    converted_.resize(nodes_.size());
    return Convert(stack_[0], 0);
  }

  // Turns the node graph into immutable PyValues, each node once, so shared
  // objects stay shared. `height` bounds the nesting even through shared nodes.
  struct Converted {
    PyValue value;
    int height = kUnvisited;
  };
  static constexpr int kUnvisited = -1;
  static constexpr int kInProgress = -2;

  PyValue Convert(size_t id, int depth) {
    Node& node = nodes_[id];
    Converted& slot = converted_[id];
    if (depth > kMaxDepth) Fail(node.offset, fmt::format("nesting deeper than {}", kMaxDepth));
    if (slot.height == kInProgress) {
      Fail(node.offset, fmt::format("a {} contains itself", TypeName(node)));
    }
    if (slot.height == kUnvisited) {
      slot.height = kInProgress;
      int height = 0;
      std::vector<PyValue> items;
      items.reserve(node.items.size());
      for (size_t item : node.items) {
        items.push_back(Convert(item, depth + 1));
        height = std::max(height, converted_[item].height + 1);
      }
      switch (node.type) {
        case NodeType::kValue:
          slot.value = std::move(node.value);
          break;
        case NodeType::kList:
        case NodeType::kSet:
          slot.value = PyValue::List(std::move(items));
          break;
        case NodeType::kTuple:
          slot.value = PyValue::Tuple(std::move(items));
          break;
        case NodeType::kDict:
          slot.value = PyValue::Dict(DictFromItems(std::move(items)));
          break;
        case NodeType::kArray:
          if (node.array->dtype.empty()) Fail(node.offset, "numpy.ndarray without a BUILD state");
          node.array->objects = std::move(items);
          slot.value = PyValue::Array(std::move(*node.array));
          break;
        case NodeType::kGlobal:
        case NodeType::kDtype:
          Fail(node.offset, fmt::format("a bare {} is not data", TypeName(node)));
      }
      slot.height = height;
    }
    if (depth + slot.height > kMaxDepth) {
      Fail(node.offset, fmt::format("nesting deeper than {}", kMaxDepth));
    }
    return slot.value;
  }

  // Keys and values alternate in `items`. A str key set twice keeps its first
  // place and its last value, as a Python dict does.
  static PyValue::DictEntries DictFromItems(std::vector<PyValue> items) {
    PyValue::DictEntries entries;
    std::unordered_map<std::string_view, size_t> str_keys;  // views of the shared key strings
    for (size_t i = 0; i < items.size(); i += 2) {
      if (items[i].kind() == PyValue::Kind::kStr) {
        const auto [it, inserted] = str_keys.emplace(items[i].AsString(), entries.size());
        if (!inserted) {
          entries[it->second].second = std::move(items[i + 1]);
          continue;
        }
      }
      entries.emplace_back(std::move(items[i]), std::move(items[i + 1]));
    }
    return entries;
  }

  std::string_view bytes_;
  const std::string& source_name_;
  size_t base_offset_;
  size_t pos_ = 0;
  size_t op_ = 0;  // offset of the opcode being executed
  std::vector<Node> nodes_;
  std::vector<size_t> stack_;
  std::vector<size_t> marks_;  // stack sizes at each open MARK
  std::unordered_map<uint64_t, size_t> memo_;
  std::vector<Converted> converted_;
};

// Protocol-2 opcodes as pickle.py names them; the unpickler above reads them all.
class Pickler {
 public:
  std::string Run(const PyValue& value) {
    out_ = "\x80\x02";  // PROTO 2
    Save(value);
    out_ += '.';  // STOP
    return out_;
  }

 private:
  void Save(const PyValue& value) {
    switch (value.kind()) {
      case PyValue::Kind::kNone:
        out_ += 'N';
        return;
      case PyValue::Kind::kBool:
        out_ += value.AsBool() ? '\x88' : '\x89';  // NEWTRUE, NEWFALSE
        return;
      case PyValue::Kind::kInt:
        SaveInt(value.AsInt());
        return;
      case PyValue::Kind::kFloat:
        out_ += 'G';  // BINFLOAT: big-endian IEEE double
        AppendBigEndian(std::bit_cast<uint64_t>(value.AsDouble()));
        return;
      case PyValue::Kind::kStr:
        out_ += 'X';  // BINUNICODE
        AppendLittleEndian(value.AsString().size(), 4);
        out_ += value.AsString();
        Memoise();
        return;
      case PyValue::Kind::kList:
        out_ += ']';  // EMPTY_LIST
        Memoise();
        SaveBatch(value.Items(), 'a', 'e');  // APPEND, APPENDS
        return;
      case PyValue::Kind::kTuple:
        SaveTuple(value.Items());
        return;
      case PyValue::Kind::kDict:
        SaveDict(value.Entries());
        return;
      case PyValue::Kind::kBytes:
      case PyValue::Kind::kNdArray:
        break;
    }
    throw InputError(fmt::format(
        "EncodePickle: expected None, bool, int, float, str, list, tuple or dict, found {}",
        value.TypeName()));
  }

  void SaveInt(int64_t v) {
    if (v >= 0 && v <= 0xff) {
      out_ += 'K';  // BININT1
      AppendLittleEndian(static_cast<uint64_t>(v), 1);
    } else if (v >= 0 && v <= 0xffff) {
      out_ += 'M';  // BININT2
      AppendLittleEndian(static_cast<uint64_t>(v), 2);
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      out_ += 'J';  // BININT
      AppendLittleEndian(static_cast<uint32_t>(static_cast<int32_t>(v)), 4);
    } else {
      // LONG1: the shortest little-endian two's complement that keeps the sign.
      int n = 1;
      while (n < 8 && (v >> (8 * n - 1)) != 0 && (v >> (8 * n - 1)) != -1) ++n;
      out_ += '\x8a';
      out_ += static_cast<char>(n);
      AppendLittleEndian(static_cast<uint64_t>(v), n);
    }
  }

  void SaveTuple(const std::vector<PyValue>& items) {
    if (items.empty()) {
      out_ += ')';  // EMPTY_TUPLE, never memoised
      return;
    }
    if (items.size() > 3) out_ += '(';  // MARK
    for (const PyValue& item : items) Save(item);
    constexpr char kTupleN[] = {'\x85', '\x86', '\x87'};  // TUPLE1..3
    out_ += items.size() > 3 ? 't' : kTupleN[items.size() - 1];
    Memoise();
  }

  void SaveDict(const PyValue::DictEntries& entries) {
    out_ += '}';  // EMPTY_DICT
    Memoise();
    for (size_t start = 0; start < entries.size(); start += kBatch) {
      const size_t end = std::min(entries.size(), start + kBatch);
      if (end - start > 1) out_ += '(';
      for (size_t i = start; i < end; ++i) {
        Save(entries[i].first);
        Save(entries[i].second);
      }
      out_ += end - start > 1 ? 'u' : 's';  // SETITEMS, SETITEM
    }
  }

  // Lists go in batches as pickle.py's _batch_appends writes them.
  void SaveBatch(const std::vector<PyValue>& items, char one, char many) {
    for (size_t start = 0; start < items.size(); start += kBatch) {
      const size_t end = std::min(items.size(), start + kBatch);
      if (end - start > 1) out_ += '(';
      for (size_t i = start; i < end; ++i) Save(items[i]);
      out_ += end - start > 1 ? many : one;
    }
  }

  // pickle.py memoises every container and str it writes; matching it keeps
  // the bytes equal to Python's for trees without shared objects.
  void Memoise() {
    if (memo_size_ < 256) {
      out_ += 'q';  // BINPUT
      AppendLittleEndian(memo_size_, 1);
    } else {
      out_ += 'r';  // LONG_BINPUT
      AppendLittleEndian(memo_size_, 4);
    }
    ++memo_size_;
  }

  void AppendLittleEndian(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_ += static_cast<char>((v >> (8 * i)) & 0xff);
  }
  void AppendBigEndian(uint64_t v) {
    for (int i = 7; i >= 0; --i) out_ += static_cast<char>((v >> (8 * i)) & 0xff);
  }

  static constexpr size_t kBatch = 1000;  // pickle.py's _BATCHSIZE
  std::string out_;
  uint64_t memo_size_ = 0;
};

}  // namespace

std::string EncodePickle(const PyValue& value) { return Pickler().Run(value); }

PyValue Unpickle(std::string_view bytes, const std::string& source_name, size_t base_offset) {
  return Unpickler(bytes, source_name, base_offset).Run();
}

}  // namespace gd::assets
