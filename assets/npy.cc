#include "assets/npy.h"

#include <fmt/format.h>

#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/pickle.h"

namespace gd::assets {
namespace {

constexpr std::string_view kMagic = "\x93NUMPY";
constexpr int kMaxHeaderDepth = 32;

[[noreturn]] void Fail(const std::string& source_name, size_t at, const std::string& message) {
  throw InputError(fmt::format("{}: byte {}: {}", source_name, at, message));
}

// The header is a Python literal, e.g. "{'descr': '<f8', 'fortran_order':
// False, 'shape': (3, 4), }". This reads the literals np.save writes (dicts,
// tuples, lists, str, int, True/False/None), evaluating nothing.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, size_t base_offset, const std::string& source_name)
      : text_(text), base_offset_(base_offset), source_name_(source_name) {}

  PyValue ParseAll() {
    PyValue value = ParseValue(0);
    SkipSpace();
    if (pos_ != text_.size()) Fail("unexpected text after the header dict");
    return value;
  }

 private:
  [[noreturn]] void Fail(const std::string& message) const {
    assets::Fail(source_name_, base_offset_ + pos_, "header: " + message);
  }
  void SkipSpace() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\n' || text_[pos_] == '\t'))
      ++pos_;
  }
  bool Consume(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool ConsumeWord(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  PyValue ParseValue(int depth) {
    if (depth > kMaxHeaderDepth) Fail("nested too deeply");
    SkipSpace();
    if (pos_ == text_.size()) Fail("ends early");
    const char c = text_[pos_];
    if (c == '{' || c == '(' || c == '[') {
      ++pos_;
      return ParseContainer(c, depth);
    }
    if (c == '\'' || c == '"') return ParseString(c);
    if (ConsumeWord("True")) return PyValue::Bool(true);
    if (ConsumeWord("False")) return PyValue::Bool(false);
    if (ConsumeWord("None")) return PyValue();
    if (c == '-' || (c >= '0' && c <= '9')) return ParseInt();
    Fail(fmt::format("unexpected character '{}'", c));
  }

  // After the opening bracket; items are comma separated, a trailing comma allowed.
  PyValue ParseContainer(char open, int depth) {
    const char close = open == '{' ? '}' : open == '(' ? ')' : ']';
    std::vector<PyValue> items;
    PyValue::DictEntries entries;
    bool comma = false;
    while (!Consume(close)) {
      if (!items.empty() || !entries.empty()) {
        if (!Consume(',')) Fail(fmt::format("expected ',' or '{}'", close));
        comma = true;
        if (Consume(close)) break;
      }
      PyValue item = ParseValue(depth + 1);
      if (open == '{') {
        if (!Consume(':')) Fail("expected ':'");
        entries.emplace_back(std::move(item), ParseValue(depth + 1));
      } else {
        items.push_back(std::move(item));
      }
    }
    if (open == '{') return PyValue::Dict(std::move(entries));
    if (open == '[') return PyValue::List(std::move(items));
    if (items.size() == 1 && !comma) return items[0];  // "(3)" is 3, as in Python
    return PyValue::Tuple(std::move(items));
  }

  PyValue ParseString(char quote) {
    const size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) Fail("unterminated string");
    const std::string_view body = text_.substr(pos_ + 1, end - pos_ - 1);
    if (body.find('\\') != std::string_view::npos) Fail("escapes in strings are not supported");
    pos_ = end + 1;
    return PyValue::Str(std::string(body));
  }

  PyValue ParseInt() {
    const bool negative = text_[pos_] == '-';
    if (negative) ++pos_;
    const size_t start = pos_;
    uint64_t magnitude = 0;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      if (magnitude > (uint64_t{1} << 62) / 10) Fail("integer too large");
      magnitude = magnitude * 10 + (text_[pos_++] - '0');
    }
    if (pos_ == start) Fail("expected digits");
    ConsumeWord("L");  // Python 2 longs in old files
    const auto value = static_cast<int64_t>(magnitude);
    return PyValue::Int(negative ? -value : value);
  }

  std::string_view text_;
  size_t base_offset_;
  const std::string& source_name_;
  size_t pos_ = 0;
};

// The header's three keys, checked, and where the data starts.
struct Header {
  std::string descr;
  std::vector<int64_t> shape;
  bool fortran_order = false;
  size_t data_offset = 0;
};

Header ParseHeader(std::string_view bytes, const std::string& source_name) {
  if (bytes.size() < 8 || bytes.substr(0, kMagic.size()) != kMagic) {
    Fail(source_name, 0, "not a .npy file (no \\x93NUMPY magic)");
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  const int minor = static_cast<unsigned char>(bytes[7]);
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    Fail(source_name, 6, fmt::format("unsupported .npy format version {}.{}", major, minor));
  }
  const size_t length_size = major == 1 ? 2 : 4;
  const size_t header_offset = 8 + length_size;
  if (bytes.size() < header_offset) {
    Fail(source_name, 8,
         fmt::format("truncated: {} bytes, the header length needs {}", bytes.size(),
                     header_offset));
  }
  uint64_t header_length = 0;
  for (size_t i = 0; i < length_size; ++i) {
    header_length |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  }
  if (header_length > bytes.size() - header_offset) {
    Fail(source_name, header_offset,
         fmt::format("truncated: the header needs {} bytes, found {}", header_length,
                     bytes.size() - header_offset));
  }

  const PyValue dict =
      HeaderParser(bytes.substr(header_offset, header_length), header_offset, source_name)
          .ParseAll();
  const auto fail = [&](const std::string& message) {
    Fail(source_name, header_offset, "header: " + message);
  };
  if (dict.kind() != PyValue::Kind::kDict) fail("expected a dict, found " + dict.DebugString());
  Header header;
  header.data_offset = header_offset + header_length;
  std::set<std::string> keys;
  for (const auto& [key, value] : dict.Entries()) {
    const std::string name = key.kind() == PyValue::Kind::kStr ? key.AsString() : key.DebugString();
    if (name != "descr" && name != "fortran_order" && name != "shape") {
      fail(fmt::format("unexpected key {}", name));
    }
    if (!keys.insert(name).second) fail(fmt::format("duplicate key {}", name));
  }
  const PyValue* descr = dict.Find("descr");
  const PyValue* fortran_order = dict.Find("fortran_order");
  const PyValue* shape = dict.Find("shape");
  if (descr == nullptr || fortran_order == nullptr || shape == nullptr) {
    fail("needs the keys descr, fortran_order and shape, found " + dict.DebugString());
  }
  if (descr->kind() != PyValue::Kind::kStr) {
    fail("structured dtypes are not supported: " + descr->DebugString());
  }
  const std::optional<std::string> normalised = NormaliseDescr(descr->AsString());
  if (!normalised) fail(fmt::format("unsupported dtype '{}'", descr->AsString()));
  header.descr = *normalised;
  if (fortran_order->kind() != PyValue::Kind::kBool) {
    fail("fortran_order is " + fortran_order->DebugString());
  }
  header.fortran_order = fortran_order->AsBool();
  if (shape->kind() != PyValue::Kind::kTuple) fail("shape is " + shape->DebugString());
  for (const PyValue& dim : shape->Items()) {
    if (dim.kind() != PyValue::Kind::kInt || dim.AsInt() < 0) {
      fail("shape is " + shape->DebugString());
    }
    header.shape.push_back(dim.AsInt());
  }
  return header;
}

}  // namespace

NdArray ParseNpy(std::string_view bytes, const std::string& source_name) {
  Header header = ParseHeader(bytes, source_name);
  const std::string_view payload = bytes.substr(header.data_offset);
  NdArray array{std::move(header.descr), std::move(header.shape), header.fortran_order, {}, {}};
  if (array.IsObject()) {
    const PyValue value = Unpickle(payload, source_name, header.data_offset);
    if (value.kind() != PyValue::Kind::kNdArray || !value.AsNdArray().IsObject()) {
      Fail(source_name, header.data_offset,
           "the pickle holds " + value.DebugString() + ", not an object array");
    }
    if (value.AsNdArray().shape != array.shape) {
      Fail(source_name, header.data_offset,
           fmt::format("the pickled array has shape {}, the header says {}",
                       value.AsNdArray().ShapeString(), array.ShapeString()));
    }
    return value.AsNdArray();
  }
  // Saturates, so that an absurd shape reports "over ..." instead of overflowing.
  uint64_t expected = array.ItemSize();
  for (int64_t dim : array.shape) {
    if (__builtin_mul_overflow(expected, static_cast<uint64_t>(dim), &expected)) {
      expected = UINT64_MAX;
    }
  }
  if (expected != payload.size()) {
    Fail(source_name, header.data_offset,
         fmt::format("expected {}{} bytes of {} data for shape {}, found {}",
                     expected == UINT64_MAX ? "over " : "", expected, array.dtype,
                     array.ShapeString(), payload.size()));
  }
  array.data = std::string(payload);
  return array;
}

std::string EncodeNpy(const std::string& dtype, const std::vector<int64_t>& shape,
                      const void* data) {
  const std::optional<std::string> descr = NormaliseDescr(dtype);
  if (!descr || *descr == "|O") {
    throw InputError(fmt::format("EncodeNpy: unsupported dtype '{}'", dtype));
  }
  NdArray array{*descr, shape, false, {}, {}};
  for (int64_t dim : shape) {
    if (dim < 0) throw InputError("EncodeNpy: negative dimension in " + array.ShapeString());
  }
  std::string header = fmt::format("{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
                                   array.dtype, array.ShapeString());
  // np.save leaves room for the first dimension to grow to 21 digits, so that
  // appending rows can rewrite the header in place; matched for equal bytes.
  constexpr size_t kGrowthAxisMaxDigits = 21;
  if (!shape.empty()) header.append(kGrowthAxisMaxDigits - std::to_string(shape[0]).size(), ' ');
  // As NumPy: 1 to 64 spaces, so a header already aligned still gets 64.
  constexpr size_t kPreamble = 10, kAlign = 64;
  header.append(kAlign - (kPreamble + header.size() + 1) % kAlign, ' ');
  header += '\n';
  if (header.size() > 0xffff) {
    throw InputError(fmt::format("EncodeNpy: a header of {} bytes needs format 2.0, not written",
                                 header.size()));
  }
  std::string out(kMagic);
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(static_cast<const char*>(data), static_cast<size_t>(array.size() * array.ItemSize()));
  return out;
}

NdArray ReadNpy(const std::filesystem::path& path) {
  return ParseNpy(ReadFileBytes(path), path.string());
}

}  // namespace gd::assets
