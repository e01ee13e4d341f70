#include "assets/npz.h"

#include <gtest/gtest.h>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

using gd::testing::InputErrorOf;
using gd::testing::Npy;
using gd::testing::NpyF8;
using gd::testing::Raw;

// Video-Depth-Anything's output: key "depths", float32 T×H×W, here 2×2×3.
TEST(NpzTest, ReadsStoredAndDeflatedArchivesByKey) {
  gd::testing::ScratchDir dir("npz");
  const std::vector<float> depths = {0.5f, 1, 1.5f, 2, 2.5f, 3, 3.5f, 4, 4.5f, 5, 5.5f, 6};
  for (const bool compress : {false, true}) {
    const auto path = dir.path() / (compress ? "c.npz" : "s.npz");
    gd::assets::WriteNpz(
        path, {{"depths", Npy("<f4", "(2, 2, 3)", Raw(depths))}, {"fps", NpyF8("()", {30})}},
        compress);
    const auto arrays = gd::assets::ReadNpz(path);
    ASSERT_EQ(arrays.size(), 2u);
    const gd::assets::NdArray& d = arrays.at("depths");
    EXPECT_EQ(d.dtype, "<f4");
    EXPECT_EQ(d.shape, (std::vector<int64_t>{2, 2, 3}));
    const std::vector<double> values = d.ToDoubles();
    ASSERT_EQ(values.size(), depths.size());
    for (size_t i = 0; i < depths.size(); ++i) EXPECT_EQ(values[i], depths[i]);
    EXPECT_EQ(gd::assets::ReadNpzArray(path, "fps").ToDoubles(), std::vector<double>{30});
  }
  // Deflating shrinks a repetitive array; storing does not.
  const std::string zeros = Npy("<f4", "(1000,)", std::string(4000, '\0'));
  gd::assets::WriteNpz(dir.path() / "z.npz", {{"a", zeros}}, true);
  EXPECT_LT(std::filesystem::file_size(dir.path() / "z.npz"), 1000u);
}

// Bytes from CPython's zipfile called as np.savez_compressed calls it
// (zipf.open(key, "w", force_zip64=True), deflated): a ZIP64 local header with
// sizes in the extra field. depths = float32 [[[0.25, 0.5], [2, 4]]].
constexpr char kSavezCompressedHex[] =
    "504b03042d000000080000002100a6b6024bffffffffffffffff0a0014006465707468732e6e707901001000900000"
    "00"
    "0000000055000000000000009bec17ea1b10c9c850c650ad9e925a9c5ca46ea5a06e9366a2aea3a09e965f54529498"
    "17"
    "9f5f94920a12774bcc294e058a17672416a402f91a863a0a4640a4a9a350ab401ee0626068b0636060b007620720db"
    "01"
    "00504b01022d032d000000080000002100a6b6024b55000000900000000a0000000000000000000000800100000000"
    "64"
    "65707468732e6e7079504b0506000000000100010038000000910000000000";

TEST(NpzTest, ReadsAnArchiveWrittenTheWayNumpyWritesIt) {
  gd::testing::ScratchDir dir("npz_numpy");
  std::string bytes;
  for (size_t i = 0; i + 1 < sizeof(kSavezCompressedHex); i += 2)
    bytes += static_cast<char>(std::stoi(std::string(kSavezCompressedHex + i, 2), nullptr, 16));
  gd::testing::WriteFile(dir.path() / "depth.npz", bytes);
  const gd::assets::NdArray depths = gd::assets::ReadNpzArray(dir.path() / "depth.npz", "depths");
  EXPECT_EQ(depths.dtype, "<f4");
  EXPECT_EQ(depths.shape, (std::vector<int64_t>{1, 2, 2}));
  EXPECT_EQ(depths.ToDoubles(), (std::vector<double>{0.25, 0.5, 2, 4}));
}

TEST(NpzTest, ErrorsNameTheFileAndMember) {
  gd::testing::ScratchDir dir("npz_errors");
  const auto path = dir.path() / "d.npz";
  gd::assets::WriteNpz(path, {{"depths", NpyF8("(2,)", {1, 2})}, {"bad", "not an npy"}}, false);
  std::string error = InputErrorOf([&] { gd::assets::ReadNpzArray(path, "disparity"); });
  EXPECT_NE(error.find("d.npz: no array 'disparity' (the archive has 'depths', 'bad')"),
            std::string::npos)
      << error;
  error = InputErrorOf([&] { gd::assets::ReadNpz(path); });
  EXPECT_NE(error.find("d.npz: member 'bad.npy'"), std::string::npos) << error;
  // A directory that declares more than the member's bytes can inflate to
  // is refused before the declared size is allocated.
  for (const bool compress : {false, true}) {
    const auto lying = dir.path() / (compress ? "lying_deflated.npz" : "lying_stored.npz");
    gd::assets::WriteNpz(lying, {{"depths", NpyF8("(64,)", std::vector<double>(64, 1.5))}},
                         compress);
    std::string bytes = gd::testing::ReadFile(lying);
    const size_t central = bytes.find("PK\x01\x02");
    ASSERT_NE(central, std::string::npos);
    bytes.replace(central + 24, 4, "\xff\xff\xff\x7f");  // uncompressed size: 2³¹ - 1
    gd::testing::WriteFile(lying, bytes);
    error = InputErrorOf([&] { gd::assets::ReadNpz(lying); });
    EXPECT_NE(error.find(lying.filename().string() +
                         ": member 'depths.npy': declares 2147483647 bytes; expected at most "),
              std::string::npos)
        << error;
  }
  gd::testing::WriteFile(dir.path() / "plain.npz", "PK but not really a zip");
  error = InputErrorOf([&] { gd::assets::ReadNpz(dir.path() / "plain.npz"); });
  EXPECT_NE(error.find("plain.npz: cannot open as an .npz (zip) archive"), std::string::npos)
      << error;
}

}  // namespace
