#include "assets/npy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "assets/error.h"
#include "assets/py_value.h"
#include "tests/support/test_support.h"

namespace {

using gd::InputError;
using gd::assets::NdArray;
using gd::assets::NormaliseDescr;
using gd::assets::ParseNpy;
using gd::assets::PyValue;
using gd::assets::ReadNpy;

// A .npy file as np.save writes it: magic, version, little-endian header
// length, the header dict padded with spaces to a multiple of 64, '\n', data.
std::string Npy(std::string_view descr, bool fortran, std::string_view shape, std::string_view data,
                int major = 1) {
  std::string header = "{'descr': '" + std::string(descr) +
                       "', 'fortran_order': " + (fortran ? "True" : "False") +
                       ", 'shape': " + std::string(shape) + ", }";
  const size_t prefix = major == 1 ? 10 : 12;
  header.append((prefix + header.size() + 1 + 63) / 64 * 64 - prefix - header.size() - 1, ' ');
  header += '\n';
  std::string out = std::string("\x93NUMPY", 6) + static_cast<char>(major) + '\0';
  for (size_t i = 0; i < prefix - 8; ++i) out += static_cast<char>(header.size() >> (8 * i));
  return out + header + std::string(data);
}

using gd::testing::Raw;

// A string literal with its NUL bytes.
template <size_t N>
std::string Lit(const char (&s)[N]) {
  return std::string(s, N - 1);
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ParseNpy(bytes, "x.npy");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

struct RealFile {
  const char* name;
  size_t records;
  double first_ffj3;  // qpos['robot0:FFJ3'] of the first record
  double last_wrjtz;  // qpos['WRJTz'] of the last record
  double qpos_sum;    // of all qpos values (math.fsum over the pickle's floats)
};

// Read with pickletools from the files: the scales are float32 values widened.
const RealFile kRealFiles[] = {
    {"core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03.npy", 246, -0.03619733825325966,
     0.13447748124599457, 1268.4911684167382},
    {"ddg-gd_banana_poisson_002.npy", 205, -0.2086605280637741, -0.02369661070406437,
     1399.0434057307066},
    {"sem-Bottle-437678d4bc6be981c8724d5673a063a6.npy", 248, -0.20733895897865295,
     -0.03762079402804375, 1334.6260835596725},
};

std::filesystem::path RealPath(const char* name) {
  return gd::testing::SharedDataDir() / "dexgraspnet_sample/dataset" / name;
}

const std::set<std::string>& QposNames() {
  static const std::set<std::string> names = [] {
    std::set<std::string> out = {"WRJTx", "WRJTy", "WRJTz", "WRJRx", "WRJRy", "WRJRz"};
    for (const char* joint :
         {"FFJ3", "FFJ2", "FFJ1", "FFJ0", "MFJ3", "MFJ2", "MFJ1", "MFJ0", "RFJ3", "RFJ2", "RFJ1",
          "RFJ0", "LFJ4", "LFJ3", "LFJ2", "LFJ1", "LFJ0", "THJ4", "THJ3", "THJ2", "THJ1", "THJ0"}) {
      out.insert(std::string("robot0:") + joint);
    }
    return out;
  }();
  return names;
}

}  // namespace

TEST(ReadNpy, DexGraspNetObjectArrays) {
  GD_REQUIRE_SHARED_DATA();
  const std::vector<double> scales = {0.06, 0.08, 0.1, 0.12, 0.15};
  for (const RealFile& file : kRealFiles) {
    SCOPED_TRACE(file.name);
    const NdArray array = ReadNpy(RealPath(file.name));
    EXPECT_EQ(array.dtype, "|O");
    EXPECT_EQ(array.shape, (std::vector<int64_t>{static_cast<int64_t>(file.records)}));
    ASSERT_EQ(array.objects.size(), file.records);
    double sum = 0;
    for (const PyValue& record : array.objects) {
      ASSERT_EQ(record.kind(), PyValue::Kind::kDict);
      EXPECT_EQ(record.Entries().size(), 2u);
      const PyValue& qpos = record.At("qpos");
      ASSERT_EQ(qpos.Entries().size(), 28u);
      std::set<std::string> names;
      for (const auto& [key, value] : qpos.Entries()) {
        names.insert(key.AsString());
        EXPECT_EQ(value.kind(), PyValue::Kind::kFloat);  // plain Python floats
        sum += value.AsDouble();
      }
      EXPECT_EQ(names, QposNames());
      // The scale is an np.float64 scalar holding a float32 value.
      const PyValue& scale = record.At("scale");
      EXPECT_EQ(scale.kind(), PyValue::Kind::kNdArray);
      EXPECT_EQ(scale.AsNdArray().dtype, "<f8");
      EXPECT_TRUE(scale.AsNdArray().shape.empty());
      const double s = scale.AsDouble();
      EXPECT_TRUE(std::any_of(scales.begin(), scales.end(), [s](double v) {
        return std::abs(s - v) < 1e-7;
      })) << s;
    }
    EXPECT_EQ(array.objects.front().At("qpos").At("robot0:FFJ3").AsDouble(), file.first_ffj3);
    EXPECT_EQ(array.objects.back().At("qpos").At("WRJTz").AsDouble(), file.last_wrjtz);
    EXPECT_NEAR(sum, file.qpos_sum, 1e-9);
  }
}

TEST(ReadNpy, EveryTruncationOfARealFileIsAnInputError) {
  GD_REQUIRE_SHARED_DATA();
  const std::string bytes = gd::testing::ReadFile(RealPath(kRealFiles[0].name));
  ASSERT_NO_THROW(ParseNpy(bytes, "whole"));
  // Every prefix through the header and the first records, the last 300, and a
  // dense sample between.
  std::vector<size_t> lengths;
  for (size_t n = 0; n < 4096; ++n) lengths.push_back(n);
  for (size_t n = 4096; n < bytes.size() - 300; n += 401) lengths.push_back(n);
  for (size_t n = bytes.size() - 300; n < bytes.size(); ++n) lengths.push_back(n);
  for (size_t n : lengths) {
    try {
      ParseNpy(std::string_view(bytes).substr(0, n), "cut.npy");
      ADD_FAILURE() << "prefix of " << n << " bytes loaded";
    } catch (const InputError& e) {
      ASSERT_EQ(std::string(e.what()).rfind("cut.npy: byte ", 0), 0u) << e.what();
    }
  }
}

TEST(ReadNpy, RandomByteFlipsInARealFileNeverCrash) {
  GD_REQUIRE_SHARED_DATA();
  const std::string bytes = gd::testing::ReadFile(RealPath(kRealFiles[1].name));
  std::mt19937 rng(7);
  int loaded = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string mutated = bytes;
    // Half the trials aim at the header and the pickle's array preamble.
    const size_t range = trial % 2 == 0 ? 300 : mutated.size();
    for (int f = 0; f < 1 + trial % 4; ++f) mutated[rng() % range] = static_cast<char>(rng());
    try {
      const NdArray array = ParseNpy(mutated, "flipped.npy");
      loaded += array.objects.size() == 205;
    } catch (const InputError&) {
    }
  }
  EXPECT_GT(loaded, 0);  // many flips land in float payloads
}

TEST(ParseNpy, NumericDtypesAndByteOrders) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const struct {
    std::string descr;
    std::string data;
    std::vector<double> expected;
  } cases[] = {
      {"<f8", Raw<double>({1.5, -2.0, 1e300}), {1.5, -2.0, 1e300}},
      {">f8", Raw<double>({1.5, -2.0, 1e300}, true), {1.5, -2.0, 1e300}},
      {"<f4", Raw<float>({0.06f, -3.5f}), {static_cast<double>(0.06f), -3.5}},
      {">f4", Raw<float>({0.06f, -3.5f}, true), {static_cast<double>(0.06f), -3.5}},
      // 1, -2, 65504 (largest), 2^-24 (smallest subnormal), inf
      {"<f2",
       Raw<uint16_t>({0x3c00, 0xc000, 0x7bff, 0x0001, 0x7c00}),
       {1, -2, 65504, std::ldexp(1.0, -24), kInf}},
      {">f2", Raw<uint16_t>({0x3c00, 0x3555}, true), {1, 0.333251953125}},
      {"|i1", Raw<int8_t>({-128, 127, 0}), {-128, 127, 0}},
      {"<i2", Raw<int16_t>({-32768, 300}), {-32768, 300}},
      {">i2", Raw<int16_t>({-32768, 300}, true), {-32768, 300}},
      {"<i4", Raw<int32_t>({-5, 1 << 30}), {-5, 1 << 30}},
      {">i4", Raw<int32_t>({-5, 1 << 30}, true), {-5, 1 << 30}},
      {"<i8",
       Raw<int64_t>({std::numeric_limits<int64_t>::min(), 42}),
       {-9223372036854775808.0, 42}},
      {">i8", Raw<int64_t>({-1, 42}, true), {-1, 42}},
      {"|u1", Raw<uint8_t>({0, 255}), {0, 255}},
      {"<u2", Raw<uint16_t>({65535}), {65535}},
      {">u4", Raw<uint32_t>({4294967295u}, true), {4294967295.0}},
      {"<u8", Raw<uint64_t>({~uint64_t{0}}), {18446744073709551615.0}},
      {"|b1", Raw<uint8_t>({1, 0, 1}), {1, 0, 1}},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.descr);
    const std::string shape = "(" + std::to_string(c.expected.size()) + ",)";
    const NdArray array = ParseNpy(Npy(c.descr, false, shape, c.data), "t.npy");
    EXPECT_EQ(array.dtype, c.descr);
    EXPECT_EQ(array.shape, (std::vector<int64_t>{static_cast<int64_t>(c.expected.size())}));
    EXPECT_EQ(array.data, c.data);
    EXPECT_EQ(array.ToDoubles(), c.expected);
  }
  const NdArray nan = ParseNpy(Npy("<f2", false, "(1,)", Raw<uint16_t>({0x7e00})), "nan.npy");
  EXPECT_TRUE(std::isnan(nan.ToDoubles()[0]));
}

TEST(ParseNpy, FortranOrderAndRanks) {
  // [[1, 2, 3], [4, 5, 6]] stored column by column.
  const NdArray matrix =
      ParseNpy(Npy("<f8", true, "(2, 3)", Raw<double>({1, 4, 2, 5, 3, 6})), "f.npy");
  EXPECT_TRUE(matrix.fortran_order);
  EXPECT_EQ(matrix.ToDoubles(), (std::vector<double>{1, 2, 3, 4, 5, 6}));

  // 3-D (2, 3, 4) holding its C index, once in C order (big-endian ints) and once in Fortran order.
  std::vector<int32_t> c_order(24);
  std::vector<int32_t> f_order(24);
  std::vector<double> expected(24);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 4; ++k) {
        const int c_index = (i * 3 + j) * 4 + k;
        c_order[c_index] = c_index;
        f_order[i + 2 * (j + 3 * k)] = c_index;
        expected[c_index] = c_index;
      }
    }
  }
  const NdArray c_cube = ParseNpy(Npy(">i4", false, "(2, 3, 4)", Raw(c_order, true)), "c.npy");
  EXPECT_EQ(c_cube.shape, (std::vector<int64_t>{2, 3, 4}));
  EXPECT_EQ(c_cube.ToDoubles(), expected);
  const NdArray f_cube = ParseNpy(Npy("<i4", true, "(2, 3, 4)", Raw(f_order)), "f.npy");
  EXPECT_EQ(f_cube.ShapeString(), "(2, 3, 4)");
  EXPECT_EQ(f_cube.ToDoubles(), expected);

  const NdArray scalar = ParseNpy(Npy("<f8", false, "()", Raw<double>({2.5})), "s.npy");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.size(), 1);
  EXPECT_EQ(scalar.ShapeString(), "()");
  EXPECT_EQ(PyValue::Array(scalar).AsDouble(), 2.5);

  EXPECT_TRUE(ParseNpy(Npy("<f8", false, "(0,)", ""), "e.npy").ToDoubles().empty());
  EXPECT_EQ(ParseNpy(Npy("<f4", true, "(3, 0)", ""), "e.npy").size(), 0);
}

TEST(ParseNpy, FormatVersionsAndHeaderSpellings) {
  const std::string data = Raw<double>({1, 2});
  for (int major : {1, 2, 3}) {
    EXPECT_EQ(ParseNpy(Npy("<f8", false, "(2,)", data, major), "v.npy").ToDoubles(),
              (std::vector<double>{1, 2}));
  }
  // Key order, quotes, spacing, no trailing comma, Python 2 longs.
  std::string header = "{\"shape\":(2L,),\"fortran_order\":False,\"descr\":\"<f8\"}";
  header.append(64 - 10 - header.size() - 1, ' ');
  const std::string file = std::string("\x93NUMPY\x01\x00", 8) +
                           static_cast<char>(header.size() + 1) + '\0' + header + "\n" + data;
  EXPECT_EQ(ParseNpy(file, "odd.npy").ToDoubles(), (std::vector<double>{1, 2}));
  // dtype strings without an explicit order are native.
  EXPECT_EQ(NormaliseDescr("f8"), "<f8");
  EXPECT_EQ(NormaliseDescr("=i4"), "<i4");
  EXPECT_EQ(NormaliseDescr("<u1"), "|u1");
  EXPECT_EQ(NormaliseDescr("?"), "|b1");
  EXPECT_EQ(NormaliseDescr("O8"), "|O");
  EXPECT_EQ(NormaliseDescr(">f2"), ">f2");
  for (const char* unsupported :
       {"<U10", "|S3", "<c16", "<M8[ns]", "i3", "b", "f1", "<f16", "", "<"}) {
    EXPECT_EQ(NormaliseDescr(unsupported), std::nullopt) << unsupported;
  }
}

TEST(ParseNpy, MalformedFilesNameTheByte) {
  EXPECT_EQ(ErrorOf(Npy("<f8", false, "(1000,)", std::string(312, '\0'))),
            "x.npy: byte 128: expected 8000 bytes of <f8 data for shape (1000,), found 312");
  EXPECT_EQ(ErrorOf(Npy("<f8", false, "(1,)", std::string(9, '\0'))),
            "x.npy: byte 128: expected 8 bytes of <f8 data for shape (1,), found 9");
  EXPECT_EQ(ErrorOf(Npy("<f8", false, "(4611686018427387904, 4)", "")),
            "x.npy: byte 128: expected over 18446744073709551615 bytes of <f8 data for shape "
            "(4611686018427387904, 4), found 0");
  const struct {
    std::string bytes;
    std::string message;
  } cases[] = {
      {"", "x.npy: byte 0: not a .npy file"},
      {"PK\x03\x04 not npy", "byte 0: not a .npy file"},
      {std::string("\x93NUMPY\x04\x00", 8) + "....", "byte 6: unsupported .npy format version 4.0"},
      {std::string("\x93NUMPY\x01\x00\x76", 9),
       "byte 8: truncated: 9 bytes, the header length needs 10"},
      {std::string("\x93NUMPY\x01\x00\x76\x00{'descr'", 18),
       "byte 10: truncated: the header needs 118 bytes, found 8"},
      {Npy("<U10", false, "(1,)", ""), "byte 10: header: unsupported dtype '<U10'"},
      {Npy("<f8', 'descr': '<f4", false, "(1,)", ""), "header: duplicate key descr"},
      {Npy("<f8", false, "(-1,)", ""), "header: shape is (-1,)"},
      {Npy("<f8", false, "[2]", ""), "header: shape is [2]"},
      {Npy("<f8", false, "(2, 'a')", ""), "header: shape is (2, 'a')"},
      {Npy("<f8", false, "(2,), 'extra': 1", ""), "header: unexpected key extra"},
      {Npy("<f8", false, "(2", ""), "header: unexpected character '}'"},
      {Npy("<f8", false, "(2 3)", ""), "header: expected ',' or ')'"},
      {Npy("<f8", false, "(99999999999999999999,)", ""), "header: integer too large"},
      {Npy("<f8", false, "(2,) + os.system('x')", ""), "header: expected ',' or '}'"},
      {Npy("<f8', 'x': 'a\\'b", false, "(2,)", ""), "header: escapes in strings are not supported"},
      {Npy("<f8", false, std::string(100, '(') + std::string(100, ')'), ""),
       "header: nested too deeply"},
  };
  for (const auto& c : cases) {
    const std::string error = ErrorOf(c.bytes);
    EXPECT_NE(error.find(c.message), std::string::npos)
        << "expected '" << c.message << "', got '" << error << "'";
  }
  // Structured dtypes and bad fortran_order, through hand-written headers.
  const auto with_header = [](std::string header) {
    header.append((10 + header.size() + 1 + 63) / 64 * 64 - 10 - header.size() - 1, ' ');
    return std::string("\x93NUMPY\x01\x00", 8) + static_cast<char>(header.size() + 1) + '\0' +
           header + "\n";
  };
  EXPECT_NE(ErrorOf(with_header("{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (1,)}"))
                .find("structured dtypes are not supported"),
            std::string::npos);
  EXPECT_NE(ErrorOf(with_header("{'descr': '<f8', 'fortran_order': 0, 'shape': (1,)}"))
                .find("fortran_order is 0"),
            std::string::npos);
  EXPECT_NE(ErrorOf(with_header("{'descr': '<f8', 'shape': (1,)}"))
                .find("needs the keys descr, fortran_order"),
            std::string::npos);
  EXPECT_NE(ErrorOf(with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (1,)} x"))
                .find("after the header"),
            std::string::npos);
  EXPECT_NE(ErrorOf(with_header("('descr', '<f8')")).find("header: expected a dict"),
            std::string::npos);
}

TEST(ParseNpy, HandBuiltObjectArray) {
  // np.save of np.array([{'a': 1}, 'x'], dtype=object): protocol 3, as in the real files.
  const std::string pickle =
      Lit("\x80\x03"
          "cnumpy.core.multiarray\n_reconstruct\ncnumpy\nndarray\nK\x00\x85"
          "C\x01"
          "b\x87R"
          "(K\x01K\x02\x85"
          "cnumpy\ndtype\nX\x02\x00\x00\x00"
          "O8\x89\x88\x87R"
          "(K\x03X\x01\x00\x00\x00|NNNJ\xff\xff\xff\xffJ\xff\xff\xff\xffK?tb"
          "\x89](}X\x01\x00\x00\x00"
          "aK\x01sX\x01\x00\x00\x00xetb.");
  const std::string file = Npy("|O", false, "(2,)", pickle);
  const NdArray array = ParseNpy(file, "o.npy");
  ASSERT_EQ(array.objects.size(), 2u);
  EXPECT_EQ(array.objects[0].At("a").AsInt(), 1);
  EXPECT_EQ(array.objects[1].AsString(), "x");
  EXPECT_THROW(array.ToDoubles(), InputError);  // a dict is not a number

  gd::testing::ScratchDir dir("npy");
  gd::testing::WriteFile(dir.path() / "o.npy", file);
  EXPECT_EQ(ReadNpy(dir.path() / "o.npy").objects.size(), 2u);
  try {
    ReadNpy(dir.path() / "missing.npy");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.npy: cannot read"), std::string::npos);
  }

  EXPECT_NE(ErrorOf(Npy("|O", false, "(3,)", pickle))
                .find("the pickled array has shape (2,), the header says (3,)"),
            std::string::npos);
  // Pickle offsets are file offsets: the payload starts at byte 128 here.
  EXPECT_NE(ErrorOf(Npy("|O", false, "(2,)", std::string("\x80\x03", 2) + "cos\nsystem\n."))
                .find("x.npy: byte 130: refusing to load global 'os.system'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Npy("|O", false, "(2,)", std::string("\x80\x03", 2) + "K\x05."))
                .find("not an object array"),
            std::string::npos);
  // Object elements convert to doubles when they are numbers.
  const NdArray numbers{"|O", {2}, false, {}, {PyValue::Int(2), PyValue::Float(0.5)}};
  EXPECT_EQ(numbers.ToDoubles(), (std::vector<double>{2, 0.5}));
}

TEST(ParseNpy, TruncationsAndFlipsOfSmallFiles) {
  const std::vector<std::string> files = {
      Npy("<f8", true, "(2, 3)", Raw<double>({1, 4, 2, 5, 3, 6})),
      Npy(">i2", false, "()", Raw<int16_t>({-3}, true), 2),
      Npy("|b1", false, "(3,)", Raw<uint8_t>({1, 0, 1}), 3),
  };
  std::mt19937 rng(11);
  for (const std::string& file : files) {
    ASSERT_NO_THROW(ParseNpy(file, "whole"));
    for (size_t n = 0; n < file.size(); ++n) {
      EXPECT_THROW(ParseNpy(std::string_view(file).substr(0, n), "cut"), InputError) << n;
    }
    for (int trial = 0; trial < 2000; ++trial) {
      std::string mutated = file;
      mutated[rng() % mutated.size()] = static_cast<char>(rng());
      try {
        ParseNpy(mutated, "flipped").ToDoubles();
      } catch (const InputError&) {
      }
    }
  }
}

// np.save(f, np.arange(6.0).reshape(2, 3)), byte for byte: the dict, 20
// spaces of room for the first axis, padding to 128 bytes, '\n', the data.
TEST(EncodeNpy, MatchesNumpysBytesForA2x3Float64Array) {
  const std::vector<double> values = {0, 1, 2, 3, 4, 5};
  const std::string bytes = gd::assets::EncodeNpy("<f8", {2, 3}, values.data());
  const std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
  const std::string expected =
      Lit("\x93NUMPY\x01\x00\x76\x00") + dict + std::string(128 - 10 - dict.size() - 1, ' ') + "\n";
  ASSERT_EQ(bytes.size(), 128u + 48u);
  EXPECT_EQ(bytes.substr(0, 128), expected);
  EXPECT_EQ(bytes.substr(128), Raw(values));
}

TEST(EncodeNpy, TupleSpellingsAndNumpysFullBlockOfPadding) {
  const float f[3] = {1.5f, -2, 3};
  const uint8_t u = 7;
  const std::string one_d = gd::assets::EncodeNpy("<f4", {3}, f);
  EXPECT_EQ(one_d.substr(10, 57), "{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }");
  const std::string zero_d = gd::assets::EncodeNpy("u1", {}, &u);
  // No growth room for a 0-d array: the padding starts right after the dict.
  EXPECT_EQ(zero_d.substr(10, 56), "{'descr': '|u1', 'fortran_order': False, 'shape': (), } ");
  EXPECT_EQ(zero_d.size(), 129u);
  EXPECT_EQ(zero_d.back(), '\x07');
  // A header that would end exactly on a 64-byte boundary gets 64 more
  // spaces, as NumPy's (64 - n % 64) padding does.
  const std::string aligned =
      gd::assets::EncodeNpy("<f8", {0, 7, 7777777777, 77777777777, 77777777777}, nullptr);
  ASSERT_EQ(aligned.size(), 192u);
  EXPECT_EQ(static_cast<unsigned char>(aligned[8]), 182u);
  EXPECT_EQ(aligned.substr(127), std::string(64, ' ') + "\n");
}

TEST(EncodeNpy, RoundTripsThroughParseNpy) {
  const std::vector<double> doubles = {0.1, -2.5e-300, 1e308, -0.0, 3, 4};
  const std::vector<float> floats = {0.25f, -1, 7};
  const std::vector<uint8_t> bytes = {0, 1, 255, 3};
  struct Case {
    std::string dtype;
    std::vector<int64_t> shape;
    const void* data;
    std::string raw;
  };
  for (const Case& c : std::vector<Case>{{"<f8", {1, 2, 3}, doubles.data(), Raw(doubles)},
                                         {"<f4", {3}, floats.data(), Raw(floats)},
                                         {"|u1", {2, 2}, bytes.data(), Raw(bytes)},
                                         {"<f8", {0, 4}, nullptr, ""}}) {
    const std::string file = gd::assets::EncodeNpy(c.dtype, c.shape, c.data);
    EXPECT_EQ((10 + static_cast<unsigned char>(file[8]) + 256 * file[9]) % 64, 0) << c.dtype;
    const NdArray array = ParseNpy(file, "encoded");
    EXPECT_EQ(array.dtype, c.dtype);
    EXPECT_EQ(array.shape, c.shape);
    EXPECT_FALSE(array.fortran_order);
    EXPECT_EQ(array.data, c.raw);
  }
  EXPECT_THROW(gd::assets::EncodeNpy("|O", {1}, nullptr), InputError);
  EXPECT_THROW(gd::assets::EncodeNpy("<c16", {1}, nullptr), InputError);
  EXPECT_THROW(gd::assets::EncodeNpy("<f8", {-1}, nullptr), InputError);
}
