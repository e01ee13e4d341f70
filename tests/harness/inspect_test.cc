// What `gdbench assets inspect --hand` prints.

#include "harness/inspect.h"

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

}  // namespace
