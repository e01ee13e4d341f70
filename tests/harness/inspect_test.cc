// What `gdbench assets inspect --hand` prints.

#include "harness/inspect.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace {

// A joint without limits prints as unlimited, not as the [0, 0] range
// MuJoCo stores for it.
TEST(InspectHandTest, UnlimitedJointsPrintAsUnlimited) {
  gd::testing::ScratchDir dir("inspect");
  gd::testing::WriteFile(dir.path() / "spin.xml", R"(<mujoco>
  <worldbody>
    <body name="palm"><geom type="box" size="0.04 0.04 0.01"/>
      <body name="a" pos="0.03 0 0.02"><joint name="bent" type="hinge" range="0 90" limited="true"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/></body>
      <body name="b" pos="-0.03 0 0.02"><joint name="spin" type="hinge" limited="false"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/></body>
    </body>
  </worldbody>
</mujoco>)");
  const std::string text = gd::harness::InspectHand((dir.path() / "spin.xml").string(), {});
  EXPECT_NE(text.find("bent             hinge [+0.0000, +1.5708] rad"), std::string::npos) << text;
  EXPECT_NE(text.find("spin             hinge unlimited (rad)"), std::string::npos) << text;
}

// A folder of objects in several forms lists each with where its unit came
// from; a folder that holds none says what it expected.
TEST(InspectAssetsTest, AFolderOfRealObjectsListsEachWithItsUnitAndParts) {
  GD_REQUIRE_SHARED_DATA();
  const std::string text = gd::harness::InspectAssets(
      gd::testing::SharedDataDir() / "real_objects",
      std::filesystem::path(GD_SOURCE_DIR) / "benchmarks/annotations/real_objects");
  using ::testing::HasSubstr;
  EXPECT_THAT(text, HasSubstr(": 16 objects"));
  EXPECT_THAT(text, HasSubstr("unit: 0.001 m per unit, from PLY header of mesh.ply ('length unit = "
                              "millimeters')"));
  EXPECT_THAT(text, HasSubstr("size 0.0312 x 0.3115 x 0.1240"));  // the hammer, in metres
  EXPECT_THAT(text, HasSubstr("parts: handle (4 pieces), body (45 pieces); from regions.yaml"));
  // One DexGraspNet object's folder is that object, not a set holding `coacd`.
  EXPECT_THAT(gd::harness::InspectAssets(gd::testing::SharedDataDir() /
                                         "dexgraspnet_sample/meshdata/"
                                         "core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03"),
              HasSubstr("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03 (dexgraspnet)"));
  gd::testing::ScratchDir empty("inspect-empty");
  EXPECT_THAT(gd::testing::InputErrorOf([&] { gd::harness::InspectAssets(empty.path()); }),
              HasSubstr("holds no object (expected coacd/decomposed.obj, an MJCF or URDF"));
}

}  // namespace
