#include <gtest/gtest.h>

#include "assets/dexgraspnet.h"
#include "assets/error.h"
#include "benchmarks/mini/mini_suite.h"
#include "tests/support/test_support.h"

namespace {

using gd::assets::DexGraspNetDataset;

TEST(MiniSuiteReaderTest, MiniSuiteReadsThroughTheDexGraspNetReader) {
  gd::testing::ScratchDir dir("mini");
  gd::benchmarks::WriteMiniSuite(dir.path());
  const DexGraspNetDataset dataset(dir.path());
  const auto objects = gd::benchmarks::BuildMiniObjects();
  ASSERT_EQ(dataset.ObjectCodes().size(), objects.size());
  for (const auto& expected : objects) {
    const gd::assets::DexGraspNetObject object = dataset.LoadObject(expected.code);
    EXPECT_EQ(object.pieces.size(), expected.pieces.size());
    EXPECT_EQ(object.piece_labels, expected.piece_labels);
    EXPECT_FALSE(dataset.HasGrasps(expected.code));
  }
  EXPECT_THROW(DexGraspNetDataset(dir.path() / "nope"), gd::InputError);
}

}  // namespace
