#include "assets/pickle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "assets/error.h"
#include "assets/py_value.h"
#include "tests/support/test_support.h"

namespace {

using gd::InputError;
using gd::assets::NdArray;
using gd::assets::PyValue;
using gd::assets::Unpickle;

std::string FromHex(std::string_view hex) {
  std::string out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) {
    out += static_cast<char>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16));
  }
  return out;
}

// The message of the InputError that unpickling `bytes` throws, or "" when it loads.
std::string ErrorOf(const std::string& bytes) {
  try {
    Unpickle(bytes, "t.pkl");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// pickle.dumps(obj, protocol=N).hex() for N = 2..5 (CPython 3.11) of
// {'ints': [0, 1, -1, 255, 256, 65535, 65536, -2**31, 2**31, 2**40, -2**63, 2**63-1],
//  'floats': (1.5, -0.0, 1e300), 'none': None, 'flags': [True, False],
//  'text': 'h\u00e9llo \u2713', 'raw': b'\x00\xffA', 'empty_bytes': b'',
//  'nested': {'t1': (1,), 't3': (1, 2, 3), 'e': ()}, 'set': {7}, 'frozen': frozenset([8]),
//  'buf': bytearray(b'xy'), 'od': collections.OrderedDict([('k', 'v')]), 3: 'int key'}
const char* const kContainers[] = {
    // protocol 2: bytes through _codecs.encode and __builtin__.bytes, sets through __builtin__.set
    "80027d7100285804000000696e747371015d7102284b004b014affffffff4bff4d00014dffff4a000001004a0000"
    "00808a0500000080008a060000000000018a0800000000000000808a08ffffffffffffff7f655806000000666c6f"
    "6174737103473ff8000000000000478000000000000000477e37e43c8800759c87710458040000006e6f6e657105"
    "4e5805000000666c61677371065d7107288889655804000000746578747108580a00000068c3a96c6c6f20e29c93"
    "71095803000000726177710a635f636f646563730a656e636f64650a710b580400000000c3bf41710c5806000000"
    "6c6174696e31710d86710e52710f580b000000656d7074795f62797465737110635f5f6275696c74696e5f5f0a62"
    "797465730a71112952711258060000006e657374656471137d7114285802000000743171154b0185711658020000"
    "00743371174b014b024b03877118580100000065711929755803000000736574711a635f5f6275696c74696e5f5f"
    "0a7365740a711b5d711c4b076185711d52711e580600000066726f7a656e711f635f5f6275696c74696e5f5f0a66"
    "726f7a656e7365740a71205d71214b086185712252712358030000006275667124635f5f6275696c74696e5f5f0a"
    "6279746561727261790a7125680b580200000078797126680d86712752712885712952712a58020000006f64712b"
    "63636f6c6c656374696f6e730a4f726465726564446963740a712c2952712d58010000006b712e58010000007671"
    "2f734b035807000000696e74206b65797130752e",
    // protocol 3: SHORT_BINBYTES
    "80037d7100285804000000696e747371015d7102284b004b014affffffff4bff4d00014dffff4a000001004a0000"
    "00808a0500000080008a060000000000018a0800000000000000808a08ffffffffffffff7f655806000000666c6f"
    "6174737103473ff8000000000000478000000000000000477e37e43c8800759c87710458040000006e6f6e657105"
    "4e5805000000666c61677371065d7107288889655804000000746578747108580a00000068c3a96c6c6f20e29c93"
    "71095803000000726177710a430300ff41710b580b000000656d7074795f6279746573710c4300710d5806000000"
    "6e6573746564710e7d710f285802000000743171104b018571115802000000743371124b014b024b038771135801"
    "000000657114297558030000007365747115636275696c74696e730a7365740a71165d71174b0761857118527119"
    "580600000066726f7a656e711a636275696c74696e730a66726f7a656e7365740a711b5d711c4b086185711d5271"
    "1e5803000000627566711f636275696c74696e730a6279746561727261790a712043027879712185712252712358"
    "020000006f64712463636f6c6c656374696f6e730a4f726465726564446963740a71252952712658010000006b71"
    "275801000000767128734b035807000000696e74206b65797129752e",
    // protocol 4: FRAME, MEMOIZE, SHORT_BINUNICODE, EMPTY_SET/ADDITEMS, FROZENSET, STACK_GLOBAL
    "80049560010000000000007d94288c04696e7473945d94284b004b014affffffff4bff4d00014dffff4a00000100"
    "4a000000808a0500000080008a060000000000018a0800000000000000808a08ffffffffffffff7f658c06666c6f"
    "61747394473ff8000000000000478000000000000000477e37e43c8800759c87948c046e6f6e65944e8c05666c61"
    "6773945d94288889658c0474657874948c0a68c3a96c6c6f20e29c93948c0372617794430300ff41948c0b656d70"
    "74795f6279746573944300948c066e6573746564947d94288c027431944b0185948c027433944b014b024b038794"
    "8c01659429758c03736574948f94284b07908c0666726f7a656e94284b0891948c03627566948c086275696c7469"
    "6e73948c096279746561727261799493944302787994859452948c026f64948c0b636f6c6c656374696f6e73948c"
    "0b4f726465726564446963749493942952948c016b948c017694734b038c07696e74206b657994752e",
    // protocol 5: BYTEARRAY8
    "8005954a010000000000007d94288c04696e7473945d94284b004b014affffffff4bff4d00014dffff4a00000100"
    "4a000000808a0500000080008a060000000000018a0800000000000000808a08ffffffffffffff7f658c06666c6f"
    "61747394473ff8000000000000478000000000000000477e37e43c8800759c87948c046e6f6e65944e8c05666c61"
    "6773945d94288889658c0474657874948c0a68c3a96c6c6f20e29c93948c0372617794430300ff41948c0b656d70"
    "74795f6279746573944300948c066e6573746564947d94288c027431944b0185948c027433944b014b024b038794"
    "8c01659429758c03736574948f94284b07908c0666726f7a656e94284b0891948c03627566949602000000000000"
    "007879948c026f64948c0b636f6c6c656374696f6e73948c0b4f726465726564446963749493942952948c016b94"
    "8c017694734b038c07696e74206b657994752e",
};

// --- A small pickle writer for what Python cannot produce here (no NumPy),
// following numpy's ndarray.__reduce__ and dtype.__reduce__.
const std::string kMark = "(";
const std::string kTupleOp = "t";
const std::string kTuple1 = "\x85";
const std::string kTuple3 = "\x87";
const std::string kReduce = "R";
const std::string kBuild = "b";
const std::string kNone = "N";
const std::string kTrue = "\x88";
const std::string kFalse = "\x89";
const std::string kStop = ".";
const std::string kProto3 = std::string("\x80\x03", 2);

std::string U32(uint32_t n) {
  std::string out(4, '\0');
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>(n >> (8 * i));
  return out;
}
std::string Int(int32_t v) { return "J" + U32(static_cast<uint32_t>(v)); }
std::string Str(std::string_view s) { return "X" + U32(s.size()) + std::string(s); }
std::string Bin(std::string_view s) { return "B" + U32(s.size()) + std::string(s); }
std::string Global(std::string_view module, std::string_view name) {
  return "c" + std::string(module) + "\n" + std::string(name) + "\n";
}
std::string IntTuple(const std::vector<int>& values) {
  std::string out = kMark;
  for (int v : values) out += Int(v);
  return out + kTupleOp;
}
// numpy.dtype(name, False, True) with the BUILD state NumPy writes.
std::string Dtype(std::string_view name, std::string_view byte_order) {
  return Global("numpy", "dtype") + Str(name) + kFalse + kTrue + kTuple3 + kReduce + kMark +
         Int(3) + Str(byte_order) + kNone + kNone + kNone + Int(-1) + Int(-1) + Int(0) + kTupleOp +
         kBuild;
}
// _reconstruct(ndarray, (0,), b'b') then BUILD (1, shape, dtype, is_fortran, data).
std::string Array(const std::vector<int>& shape, const std::string& dtype, bool fortran,
                  const std::string& data) {
  return Global("numpy.core.multiarray", "_reconstruct") + Global("numpy", "ndarray") + Int(0) +
         kTuple1 + Bin("b") + kTuple3 + kReduce + kMark + Int(1) + IntTuple(shape) + dtype +
         (fortran ? kTrue : kFalse) + data + kTupleOp + kBuild;
}
using gd::testing::Raw;

std::vector<std::string> ValidFixtures() {
  std::vector<std::string> fixtures;
  for (const char* hex : kContainers) fixtures.push_back(FromHex(hex));
  fixtures.push_back(kProto3 +
                     Array({2, 2}, Dtype("f8", "<"), true, Bin(Raw<double>({1, 2, 3, 4}))) + kStop);
  fixtures.push_back(kProto3 +
                     Array({2}, Dtype("O8", "|"), false,
                           "]" + kMark + "}" + Str("a") +
                               Global("numpy.core.multiarray", "scalar") + Dtype("f8", "<") +
                               Bin(Raw<double>({0.1})) + "\x86" + kReduce + "s" + Str("x") + "e") +
                     kStop);
  return fixtures;
}

// Protocol 2 pickles bytes as _codecs.encode(latin-1 text, 'latin1'), also
// inside ndarray states.
std::string Latin1AsUtf8(const std::string& bytes) {
  std::string out;
  for (char c : bytes) {
    const auto b = static_cast<unsigned char>(c);
    if (b < 0x80) {
      out += c;
    } else {
      out += static_cast<char>(0xc0 | (b >> 6));
      out += static_cast<char>(0x80 | (b & 0x3f));
    }
  }
  return out;
}

std::string NestedLists(int depth) {
  return std::string("\x80\x02", 2) + std::string(depth, ']') + std::string(depth - 1, 'a') + ".";
}

}  // namespace

TEST(Unpickle, PlainContainersInProtocols2To5) {
  for (const char* hex : kContainers) {
    const PyValue value = Unpickle(FromHex(hex), "containers.pkl");
    SCOPED_TRACE(value.DebugString());
    ASSERT_EQ(value.kind(), PyValue::Kind::kDict);
    const std::vector<int64_t> ints = {0,
                                       1,
                                       -1,
                                       255,
                                       256,
                                       65535,
                                       65536,
                                       -2147483648LL,
                                       1LL << 31,
                                       1LL << 40,
                                       std::numeric_limits<int64_t>::min(),
                                       std::numeric_limits<int64_t>::max()};
    const auto& items = value.At("ints").Items();
    ASSERT_EQ(items.size(), ints.size());
    for (size_t i = 0; i < ints.size(); ++i) EXPECT_EQ(items[i].AsInt(), ints[i]) << i;
    const PyValue& floats = value.At("floats");
    EXPECT_EQ(floats.kind(), PyValue::Kind::kTuple);
    EXPECT_EQ(floats.Items()[0].AsDouble(), 1.5);
    EXPECT_TRUE(std::signbit(floats.Items()[1].AsDouble()));
    EXPECT_EQ(floats.Items()[2].AsDouble(), 1e300);
    EXPECT_TRUE(value.At("none").IsNone());
    EXPECT_TRUE(value.At("flags").Items()[0].AsBool());
    EXPECT_FALSE(value.At("flags").Items()[1].AsBool());
    EXPECT_EQ(value.At("text").AsString(), "h\xc3\xa9llo \xe2\x9c\x93");
    EXPECT_EQ(value.At("raw").AsBytes(), std::string("\x00\xff\x41", 3));
    EXPECT_EQ(value.At("empty_bytes").AsBytes(), "");
    const PyValue& nested = value.At("nested");
    EXPECT_EQ(nested.At("t1").kind(), PyValue::Kind::kTuple);
    EXPECT_EQ(nested.At("t1").Items().size(), 1u);
    EXPECT_EQ(nested.At("t3").Items()[2].AsInt(), 3);
    EXPECT_EQ(nested.At("e").kind(), PyValue::Kind::kTuple);
    EXPECT_TRUE(nested.At("e").Items().empty());
    ASSERT_EQ(value.At("set").Items().size(), 1u);
    EXPECT_EQ(value.At("set").Items()[0].AsInt(), 7);
    EXPECT_EQ(value.At("frozen").Items()[0].AsInt(), 8);
    EXPECT_EQ(value.At("buf").AsBytes(), "xy");
    EXPECT_EQ(value.At("od").At("k").AsString(), "v");
    const auto& [last_key, last_value] = value.Entries().back();
    EXPECT_EQ(last_key.AsInt(), 3);
    EXPECT_EQ(last_value.AsString(), "int key");
    EXPECT_EQ(value.Entries().size(), 13u);
  }
}

TEST(Unpickle, MemoSharesObjectsAsPythonDoes) {
  // l = [1, 2]; pickle.dumps({'a': l, 'b': l}, protocol=2)
  const PyValue shared = Unpickle(
      FromHex("80027d71002858010000006171015d7102284b014b026558010000006271036802752e"), "s");
  EXPECT_EQ(shared.At("b").Items().size(), 2u);
  EXPECT_EQ(shared.At("b").Items()[1].AsInt(), 2);
  // EMPTY_LIST, BINPUT 0, 1, APPEND, BINGET 0, TUPLE2: the memo entry sees the
  // APPEND made after it was stored.
  const PyValue mutated = Unpickle(FromHex("80025d71004b01616800862e"), "m");
  ASSERT_EQ(mutated.Items().size(), 2u);
  EXPECT_EQ(mutated.Items()[1].Items().size(), 1u);
  // DUP, POP, POP_MARK
  EXPECT_EQ(Unpickle(FromHex("284b05314b073230852e"), "d").Items()[0].AsInt(), 7);
}

TEST(Unpickle, NumpyFloatArray) {
  const std::vector<double> values = {1.5, -2.0, 3.25, 4.0, 5e-300, -6.0};
  const PyValue value =
      Unpickle(kProto3 + Array({2, 3}, Dtype("f8", "<"), false, Bin(Raw(values))) + kStop, "a");
  const NdArray& array = value.AsNdArray();
  EXPECT_EQ(array.dtype, "<f8");
  EXPECT_EQ(array.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_FALSE(array.fortran_order);
  EXPECT_EQ(array.ToDoubles(), values);
  EXPECT_EQ(array.ShapeString(), "(2, 3)");
}

TEST(Unpickle, NumpyBigEndianFortranIntArray) {
  // [[1, 2, 3], [4, 5, 6]] in Fortran memory order: columns first.
  const std::string data = Raw<int32_t>({1, 4, 2, 5, -3, 6}, /*big_endian=*/true);
  const PyValue value =
      Unpickle(kProto3 + Array({2, 3}, Dtype("i4", ">"), true, Bin(data)) + kStop, "a");
  const NdArray& array = value.AsNdArray();
  EXPECT_EQ(array.dtype, ">i4");
  EXPECT_TRUE(array.fortran_order);
  EXPECT_EQ(array.ToDoubles(), (std::vector<double>{1, 2, -3, 4, 5, 6}));
}

TEST(Unpickle, NumpyObjectArray) {
  const std::string objects = "]" + kMark + "}" + Str("a") + Int(1) + "s" + Str("x") + kNone + "e";
  const PyValue value =
      Unpickle(kProto3 + Array({3}, Dtype("O8", "|"), false, objects) + kStop, "o");
  const NdArray& array = value.AsNdArray();
  EXPECT_EQ(array.dtype, "|O");
  EXPECT_TRUE(array.IsObject());
  ASSERT_EQ(array.objects.size(), 3u);
  EXPECT_EQ(array.objects[0].At("a").AsInt(), 1);
  EXPECT_EQ(array.objects[1].AsString(), "x");
  EXPECT_TRUE(array.objects[2].IsNone());
  // The element count must match the shape.
  EXPECT_NE(ErrorOf(kProto3 + Array({4}, Dtype("O8", "|"), false, objects) + kStop)
                .find("object array of shape (4,) has 3 elements"),
            std::string::npos);
}

TEST(Unpickle, NumpyScalarsInsideDicts) {
  // {'f': np.float64(0.06), 'g': np.float32(0.06), 'i': np.int64(-5)} (NumPy 2 module for 'i')
  const std::string pickle =
      kProto3 + "}" + kMark + Str("f") + Global("numpy.core.multiarray", "scalar") +
      Dtype("f8", "<") + Bin(Raw<double>({0.06})) + "\x86" + kReduce + Str("g") +
      Global("numpy.core.multiarray", "scalar") + Dtype("f4", "<") + Bin(Raw<float>({0.06f})) +
      "\x86" + kReduce + Str("i") + Global("numpy._core.multiarray", "scalar") + Dtype("i8", ">") +
      Bin(Raw<int64_t>({-5}, true)) + "\x86" + kReduce + "u" + kStop;
  const PyValue value = Unpickle(pickle, "scalars");
  EXPECT_EQ(value.At("f").kind(), PyValue::Kind::kNdArray);
  EXPECT_TRUE(value.At("f").AsNdArray().shape.empty());
  EXPECT_EQ(value.At("f").AsDouble(), 0.06);
  EXPECT_EQ(value.At("g").AsDouble(), static_cast<double>(0.06f));
  EXPECT_EQ(value.At("g").AsNdArray().dtype, "<f4");
  EXPECT_EQ(value.At("i").AsInt(), -5);
  EXPECT_EQ(value.At("i").AsDouble(), -5.0);
  // A scalar's bytes must match its dtype.
  EXPECT_NE(ErrorOf(kProto3 + Global("numpy.core.multiarray", "scalar") + Dtype("f8", "<") +
                    Bin("abc") + "\x86" + kReduce + kStop)
                .find("<f8 array of shape () needs 8 bytes, found 3"),
            std::string::npos);
}

TEST(Unpickle, Protocol5FromBufferArray) {
  // ndarray.__reduce_ex__(5): _frombuffer(bytearray, dtype, shape, order), here Fortran.
  const std::string data = Raw<uint16_t>({1, 2, 3, 65535});
  const std::string args = kMark + "\x96" + Raw<uint64_t>({data.size()}) + data + Dtype("u2", "<") +
                           IntTuple({2, 2}) + Str("F") + kTupleOp;
  const PyValue value =
      Unpickle(std::string("\x80\x05", 2) + Global("numpy.core.numeric", "_frombuffer") + args +
                   kReduce + kStop,
               "p5");
  EXPECT_EQ(value.AsNdArray().dtype, "<u2");
  EXPECT_EQ(value.AsNdArray().ToDoubles(), (std::vector<double>{1, 3, 2, 65535}));
}

TEST(Unpickle, Protocol2BytesThroughCodecsEncode) {
  const std::vector<double> values = {1.0, -0.5, 1e-3};
  const std::string data = Global("_codecs", "encode") + Str(Latin1AsUtf8(Raw(values))) +
                           Str("latin1") + "\x86" + kReduce;
  const PyValue value = Unpickle(
      std::string("\x80\x02", 2) + Array({3}, Dtype("f8", "<"), false, data) + kStop, "p2");
  EXPECT_EQ(value.AsNdArray().ToDoubles(), values);
  EXPECT_NE(ErrorOf(Global("_codecs", "encode") + Str("\xe2\x9c\x93") + Str("latin1") + "\x86" +
                    kReduce + kStop)
                .find("U+2713 is not latin-1"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(Global("_codecs", "encode") + Str("a") + Str("rot13") + "\x86" + kReduce + kStop)
          .find("rot13"),
      std::string::npos);
}

TEST(Unpickle, RefusesGlobalsOutsideTheAllowlist) {
  const struct {
    std::string bytes;
    std::string where_and_name;
  } cases[] = {
      {std::string("\x80\x02", 2) + "cos\nsystem\n(S'echo hi'\ntR.",
       "byte 2: refusing to load global 'os.system'"},
      {FromHex("800263706f7369780a73797374656d0a71002e"),  // pickle.dumps(os.system)
       "byte 2: refusing to load global 'posix.system'"},
      {FromHex("8003636275696c74696e730a6576616c0a71002e"),  // pickle.dumps(eval, protocol=3)
       "byte 2: refusing to load global 'builtins.eval'"},
      {FromHex("80049515000000000000008c086275696c74696e73948c046576616c9493942e"),  // protocol 4:
                                                                                     // STACK_GLOBAL
       "byte 29: refusing to load global 'builtins.eval'"},
      {std::string("\x80\x02", 2) + "c__builtin__\neval\n.",
       "byte 2: refusing to load global '__builtin__.eval'"},
      {std::string("\x80\x02", 2) + "csubprocess\nPopen\n.",
       "byte 2: refusing to load global 'subprocess.Popen'"},
      {std::string("\x80\x02", 2) + "cnumpy\nload\n.",
       "byte 2: refusing to load global 'numpy.load'"},
      {std::string("\x80\x02", 2) + "cbuiltins\ngetattr\n.",
       "byte 2: refusing to load global 'builtins.getattr'"},
  };
  for (const auto& c : cases) {
    const std::string error = ErrorOf(c.bytes);
    EXPECT_NE(error.find("t.pkl: " + c.where_and_name), std::string::npos) << error;
    EXPECT_NE(error.find("only NumPy arrays and plain containers are allowed"), std::string::npos)
        << error;
  }
  // Deeper in a stream the offset is that of the GLOBAL opcode.
  EXPECT_NE(ErrorOf(std::string("\x80\x02]", 3) + "cos\nsystem\n.")
                .find("byte 3: refusing to load global 'os.system'"),
            std::string::npos);
  // Allowed names used as something else are refused too.
  EXPECT_NE(
      ErrorOf(kProto3 + Global("numpy.core.multiarray", "_reconstruct") + Global("numpy", "dtype") +
              Int(0) + kTuple1 + Bin("b") + kTuple3 + kReduce + kStop)
          .find("_reconstruct may only build a numpy.ndarray"),
      std::string::npos);
  EXPECT_NE(ErrorOf(kProto3 + Global("numpy", "ndarray") + ")" + kReduce + kStop)
                .find("only be rebuilt through"),
            std::string::npos);
}

TEST(Unpickle, MalformedStreamsAreInputErrors) {
  const std::string p2("\x80\x02", 2);
  const struct {
    std::string bytes;
    std::string message;
  } cases[] = {
      {"", "t.pkl: byte 0: truncated: the stream ends before STOP"},
      {p2 + "N", "byte 3: truncated: the stream ends before STOP"},
      {p2 + "a.", "byte 2: stack underflow"},
      {p2 + "](a.", "byte 4: stack underflow"},  // a MARK hides what is below it
      {p2 + "Nt.", "byte 3: no MARK to pop to"},
      {p2 + "N\x86.", "byte 3: stack underflow"},
      {p2 + "h\x05.", "byte 2: memo index 5 was never stored"},
      {p2 + std::string("j\xff\xff\xff\xff.", 6), "memo index 4294967295 was never stored"},
      {p2 + FromHex("71002e"), "byte 2: stack underflow"},  // BINPUT 0
      {p2 + "X\xff\xff\xff\x7f", "byte 2: truncated: the argument needs 2147483647 bytes, 0 left"},
      {p2 + "\x8d" + std::string("\x00\x00\x00\x00\x00\x00\x00\x80", 8) + "abc",
       "truncated: the argument needs 9223372036854775808 bytes, 3 left"},
      {p2 + std::string("\x8b\xff\xff\xff\x7f", 5), "truncated"},
      {p2 + std::string("\x8b\xff\xff\xff\xff", 5), "negative LONG4 length"},
      {p2 + "\x95" + std::string("\xff\xff\xff\xff\xff\xff\xff\xff", 8) + "N.",
       "byte 2: truncated: frame of"},
      {p2 + "J\x01\x02", "truncated: the argument needs 4 bytes, 2 left"},
      {p2 + "cos", "truncated: the argument line has no end"},
      {p2 + "\xff", "byte 2: unsupported pickle opcode 0xff"},
      {p2 + "P1\n.", "unsupported pickle opcode 0x50"},  // persistent ids
      {std::string("\x80\x05", 2) + "\x97.",
       "unsupported pickle opcode 0x97"},  // out-of-band buffer
      {"\x80\x06N.", "byte 0: unsupported pickle protocol 6"},
      {p2 + std::string("\x8a\x09\x00\x00\x00\x00\x00\x00\x00\x80\x00.", 12),
       "does not fit in 64 bits"},  // 2**63
      {p2 + std::string("\x8a\x09\x00\x00\x00\x00\x00\x00\x00\x00\x40.", 12),
       "does not fit in 64 bits"},  // 2**70
      {p2 + "N.x", "byte 4: 1 bytes after STOP"},
      {p2 + "NN.", "byte 4: STOP with 2 objects on the stack"},
      {p2 + "(N.", "STOP inside a MARK"},
      {p2 + ".", "STOP with 0 objects"},
      {p2 + std::string("X\x01\x00\x00\x00\xff.", 7), "str is not valid UTF-8"},
      {p2 + std::string("X\x02\x00\x00\x00\xc0\xaf.", 8),
       "str is not valid UTF-8"},  // overlong '/'
      {p2 + "}" + Int(1) + "a.", "byte 8: expected list, found dict"},
      {p2 + "}(" + Int(1) + "u.", "SETITEMS with an odd number of items"},
      {p2 + "])b.", "BUILD on a list is not supported"},
      {p2 + FromHex("5d71006800612e"), "byte 2: a list contains itself"},
      {p2 + Dtype("f8", "<") + ".", "a bare numpy.dtype is not data"},
      {p2 + Dtype("U8", "<") + ".", "unsupported dtype 'U8'"},
      {p2 + Global("numpy", "dtype") + Str("f8") + kTuple1 + kReduce + kMark + Int(3) +
           Global("numpy", "dtype") + kNone + kNone + kNone + kTupleOp + kBuild + ".",
       "expected a plain value, found global"},
      {p2 + Global("numpy", "dtype") + Str("f8") + kTuple1 + kReduce + kMark + Int(3) + Str("<") +
           kNone + "(" + Str("a") + "t" + kNone + kTupleOp + kBuild + ".",
       "structured and subarray dtypes are not supported"},
      {p2 + Global("numpy", "dtype") + Str("f8") + kTuple1 + kReduce + kMark + Int(3) + Str("?") +
           kNone + kNone + kNone + kTupleOp + kBuild + ".",
       "bad byte order '?' for dtype <f8"},
      {p2 + Global("numpy.core.multiarray", "_reconstruct") + Global("numpy", "ndarray") + Int(0) +
           kTuple1 + Bin("b") + kTuple3 + kReduce + ".",
       "numpy.ndarray without a BUILD state"},
      {p2 + Array({2}, Dtype("f8", "<"), false, Bin("12345678")) + ".",
       "<f8 array of shape (2,) needs 16 bytes, found 8"},
      {p2 + Array({-1}, Dtype("f8", "<"), false, Bin("")) + ".", "negative array dimension -1"},
      {p2 + Array({1 << 30, 1 << 30, 1 << 30}, Dtype("f8", "<"), false, Bin("")) + ".",
       "needs too many bytes, found 0"},
      {p2 + Array({2}, Dtype("f8", "<"), false, Str("x")) + ".", "expected bytes, found str"},
      {p2 + Global("collections", "OrderedDict") + Int(1) + kTuple1 + kReduce + ".",
       "got 1 arguments, expected 0 to 0"},
      {p2 + "N)R.", "expected global, found NoneType"},
      {p2 + "\x92.", "stack underflow"},
  };
  for (const auto& c : cases) {
    const std::string error = ErrorOf(c.bytes);
    EXPECT_NE(error.find(c.message), std::string::npos)
        << "expected '" << c.message << "', got '" << error << "'";
  }
}

TEST(Unpickle, NestingIsBounded) {
  const PyValue deep = Unpickle(NestedLists(1001), "deep");  // innermost at depth 1000
  EXPECT_EQ(deep.Items().size(), 1u);
  EXPECT_NE(ErrorOf(NestedLists(1002)).find("nesting deeper than 1000"), std::string::npos);
  EXPECT_NE(ErrorOf(std::string(200000, '(') + std::string(200000, 't') + ".")
                .find("nesting deeper than 1000"),
            std::string::npos);
  // Sharing must not hide depth: A (600 deep) memoized, then put inside B (600 deep).
  const std::string a = std::string(600, ']') + std::string(599, 'a') + "q\x01";
  const std::string b = std::string(600, ']') + "h\x01" + std::string(600, 'a');
  EXPECT_NE(ErrorOf(std::string("\x80\x02", 2) + a + b + "\x86.").find("nesting deeper than 1000"),
            std::string::npos);
  // The same A twice at depth 1 is fine, and shared.
  const PyValue twice = Unpickle(std::string("\x80\x02", 2) + a + "h\x01\x86.", "twice");
  EXPECT_EQ(twice.Items().size(), 2u);
}

TEST(PyValue, AccessorsAndMessages) {
  NdArray scalar{"<f8", {}, false, Raw<double>({0.25}), {}};
  NdArray one{">i2", {1}, false, Raw<int16_t>({-7}, true), {}};
  NdArray big{"<u8", {}, false, Raw<uint64_t>({~uint64_t{0}}), {}};
  NdArray flag{"|b1", {}, false, std::string(1, '\1'), {}};
  EXPECT_EQ(PyValue::Array(scalar).AsDouble(), 0.25);
  EXPECT_EQ(PyValue::Array(one).AsDouble(), -7.0);
  EXPECT_EQ(PyValue::Array(one).AsInt(), -7);
  EXPECT_EQ(PyValue::Array(big).AsDouble(), 18446744073709551615.0);
  EXPECT_THROW(PyValue::Array(big).AsInt(), InputError);
  EXPECT_THROW(PyValue::Array(scalar).AsInt(), InputError);
  EXPECT_TRUE(PyValue::Array(flag).AsBool());
  EXPECT_EQ(PyValue::Int(3).AsDouble(), 3.0);
  EXPECT_EQ(PyValue::Bool(true).AsDouble(), 1.0);
  EXPECT_EQ(PyValue::Bool(true).AsInt(), 1);
  EXPECT_THROW(PyValue::Float(1.0).AsInt(), InputError);
  EXPECT_THROW(PyValue::Str("1").AsDouble(), InputError);
  EXPECT_THROW(PyValue().AsString(), InputError);
  EXPECT_THROW(PyValue::Array(NdArray{"<f8", {2}, false, Raw<double>({1, 2}), {}}).AsDouble(),
               InputError);
  // Inconsistent hand-made arrays are errors, not reads past the end.
  EXPECT_THROW(PyValue::Array(NdArray{"<f8", {}, false, "abc", {}}).AsDouble(), InputError);
  EXPECT_THROW((NdArray{"<c16", {1}, false, std::string(16, '\0'), {}}.ToDoubles()), InputError);

  const PyValue dict = PyValue::Dict({{PyValue::Str("qpos"), PyValue::List({PyValue::Float(0.5)})},
                                      {PyValue::Int(1), PyValue::Str("one")}});
  EXPECT_EQ(dict.Find("qpos")->Items()[0].AsDouble(), 0.5);
  EXPECT_EQ(dict.Find("scale"), nullptr);
  try {
    dict.At("scale");
    FAIL() << "At did not throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing key 'scale'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PyValue::List({}).Find("x"), InputError);
  EXPECT_THROW(dict.Items(), InputError);
  EXPECT_EQ(dict.DebugString(), "{'qpos': [0.5], 1: 'one'}");
  EXPECT_EQ(PyValue::Tuple({PyValue::Int(1)}).DebugString(), "(1,)");
  EXPECT_EQ(PyValue::Array(scalar).DebugString(), "ndarray(<f8 () 0.25)");
  EXPECT_EQ(PyValue::List(std::vector<PyValue>(10, PyValue::Bool(false))).DebugString(),
            "[False, False, False, ...7 more]");
  EXPECT_EQ(std::string(PyValue::Bytes("x").TypeName()), "bytes");
  try {
    PyValue::Str("abc").AsDouble();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "expected a number, found str 'abc'");
  }
  // Copies share their contents.
  const PyValue copy = dict;
  EXPECT_EQ(&copy.Entries(), &dict.Entries());
}

TEST(PyValue, DuplicateStrKeysKeepTheLastValue) {
  const PyValue value = Unpickle(std::string("\x80\x02}", 3) + Str("a") + Int(1) + "s" + Str("b") +
                                     Int(2) + "s" + Str("a") + Int(3) + "s.",
                                 "dup");
  ASSERT_EQ(value.Entries().size(), 2u);
  EXPECT_EQ(value.Entries()[0].first.AsString(), "a");
  EXPECT_EQ(value.At("a").AsInt(), 3);
}

TEST(Unpickle, EveryTruncationIsAnInputError) {
  for (const std::string& fixture : ValidFixtures()) {
    ASSERT_NO_THROW(Unpickle(fixture, "whole"));
    for (size_t length = 0; length < fixture.size(); ++length) {
      EXPECT_THROW(Unpickle(std::string_view(fixture).substr(0, length), "cut"), InputError)
          << length;
    }
  }
}

TEST(Unpickle, RandomByteFlipsNeverCrash) {
  std::mt19937 rng(20240611);
  int loaded = 0;
  int refused = 0;
  for (const std::string& fixture : ValidFixtures()) {
    for (int trial = 0; trial < 3000; ++trial) {
      std::string mutated = fixture;
      const int flips = 1 + static_cast<int>(rng() % 3);
      for (int f = 0; f < flips; ++f) mutated[rng() % mutated.size()] = static_cast<char>(rng());
      try {
        const PyValue value = Unpickle(mutated, "flipped");
        value.DebugString();
        ++loaded;
      } catch (const InputError&) {
        ++refused;
      }
    }
  }
  EXPECT_GT(loaded, 0);
  EXPECT_GT(refused, 0);
}

namespace {

using gd::assets::EncodePickle;

TEST(EncodePickleTest, MatchesPythonProtocol2Bytes) {
  // pickle.dumps((None, None, None, {'009_pan': 'saucepan.n.01',
  //               '124_paint_roller': 'paint_roller.n.01'}), protocol=2)
  const PyValue misc = PyValue::Tuple(
      {PyValue(), PyValue(), PyValue(),
       PyValue::Dict({{PyValue::Str("009_pan"), PyValue::Str("saucepan.n.01")},
                      {PyValue::Str("124_paint_roller"), PyValue::Str("paint_roller.n.01")}})});
  EXPECT_EQ(EncodePickle(misc),
            FromHex("8002284e4e4e7d71002858070000003030395f70616e7101580d000000736175636570616e2e"
                    "6e2e3031710258100000003132345f7061696e745f726f6c6c6572710358110000007061696e"
                    "745f726f6c6c65722e6e2e30317104757471052e"));
  // pickle.dumps([1, -1, 300, 70000, 2**40, 0.5, True, 'é', (1,), {}], protocol=2)
  const PyValue list = PyValue::List(
      {PyValue::Int(1), PyValue::Int(-1), PyValue::Int(300), PyValue::Int(70000),
       PyValue::Int(int64_t{1} << 40), PyValue::Float(0.5), PyValue::Bool(true),
       PyValue::Str("\xc3\xa9"), PyValue::Tuple({PyValue::Int(1)}), PyValue::Dict({})});
  EXPECT_EQ(EncodePickle(list),
            FromHex("80025d7100284b014affffffff4d2c014a701101008a06000000000001473fe000000000000088"
                    "5802000000c3a971014b018571027d7103652e"));
}

TEST(EncodePickleTest, ReadsBackThroughUnpickle) {
  std::vector<PyValue> many;
  for (int i = 0; i < 1001; ++i) many.push_back(PyValue::Int(i * 1000003));
  const PyValue value = PyValue::Dict(
      {{PyValue::Str("many"), PyValue::List(many)},
       {PyValue::Str("mixed"),
        PyValue::Tuple({PyValue(), PyValue::Bool(false), PyValue::Int(-(int64_t{1} << 62)),
                        PyValue::Float(-1.25), PyValue::Str("x")})}});
  const PyValue back = Unpickle(EncodePickle(value), "encoded.pkl");
  const PyValue& list = back.At("many");
  ASSERT_EQ(list.Items().size(), 1001u);
  EXPECT_EQ(list.Items()[1000].AsInt(), 1000 * int64_t{1000003});
  const std::vector<PyValue>& mixed = back.At("mixed").Items();
  ASSERT_EQ(mixed.size(), 5u);
  EXPECT_TRUE(mixed[0].IsNone());
  EXPECT_FALSE(mixed[1].AsBool());
  EXPECT_EQ(mixed[2].AsInt(), -(int64_t{1} << 62));
  EXPECT_EQ(mixed[3].AsDouble(), -1.25);
  EXPECT_EQ(mixed[4].AsString(), "x");
}

TEST(EncodePickleTest, RefusesWhatProtocol2WritesThroughGlobals) {
  try {
    EncodePickle(PyValue::List({PyValue::Bytes("ab")}));
    FAIL() << "bytes were encoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("found bytes"), std::string::npos) << e.what();
  }
}

}  // namespace
