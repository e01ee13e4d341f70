#include "assets/hand_model.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

using gd::assets::HandModel;
using gd::assets::LoadHand;

std::vector<std::string> Fingers(const HandModel& hand) {
  std::vector<std::string> fingers;
  for (const auto& t : hand.fingertips) fingers.push_back(t.finger);
  return fingers;
}

bool HasNote(const HandModel& hand, const std::string& text) {
  return std::any_of(hand.notes.begin(), hand.notes.end(),
                     [&](const std::string& n) { return n.find(text) != std::string::npos; });
}

TEST(HandModelTest, DexGraspNetShadowMjcfLoadsAfterRepairs) {
  GD_REQUIRE_SHARED_DATA();
  const auto dir = gd::testing::SharedDataDir() / "hands/dexgraspnet_shadow";
  // Its meshdir is relative to DexGraspNet's own working directory: re-root it.
  const HandModel hand = LoadHand((dir / "shadow_hand_wrist_free.xml").string(),
                                  {.search_paths = {}, .asset_root = dir / "meshes"});
  EXPECT_EQ(hand.root_body, "robot0:palm");
  ASSERT_EQ(hand.joints.size(), 22u);
  EXPECT_EQ(hand.joints.front().name, "robot0:FFJ3");
  EXPECT_EQ(hand.joints.back().name, "robot0:THJ0");
  EXPECT_NEAR(hand.joints[0].lower, -0.349, 1e-12);
  EXPECT_NEAR(hand.joints[0].upper, 0.349, 1e-12);
  EXPECT_EQ(Fingers(hand),
            (std::vector<std::string>{"thumb", "index", "middle", "ring", "little"}));
  EXPECT_EQ(hand.fingertips[0].body, "robot0:thdistal");
  // The actuators and sensors for the absent wrist joints were dropped, and said so.
  EXPECT_TRUE(HasNote(hand, "robot0:WRJ1"));
  EXPECT_TRUE(HasNote(hand, "robot0:A_WRJ0"));
  // contact_points.json beside the file: DexGraspNet's candidate points.
  EXPECT_GT(hand.contact_candidates.size(), 50u);
  EXPECT_NEAR(hand.TotalMass(), 0.611, 0.02);  // measured in the reference notes
}

TEST(HandModelTest, DexGraspNetShadowWithoutReRootingNamesTheMissingMesh) {
  GD_REQUIRE_SHARED_DATA();
  const auto file =
      gd::testing::SharedDataDir() / "hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml";
  try {
    LoadHand(file.string());
    FAIL() << "expected an error";
  } catch (const gd::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("forearm_electric.obj"), std::string::npos) << what;
    EXPECT_NE(what.find("asset root"), std::string::npos) << what;
  }
}

TEST(HandModelTest, DexGraspNetAllegroUrdfWithPackageUris) {
  GD_REQUIRE_SHARED_DATA();
  const auto file = gd::testing::SharedDataDir() /
                    "hands/dexgraspnet_allegro/allegro_hand_description_right.urdf";
  const HandModel hand = LoadHand(file.string());
  EXPECT_EQ(hand.root_body, "base_link");
  ASSERT_EQ(hand.joints.size(), 16u);
  EXPECT_EQ(hand.joints[0].name, "joint_0.0");
  EXPECT_NEAR(hand.joints[12].lower, 0.263, 1e-9);
  EXPECT_NEAR(hand.joints[12].upper, 1.396, 1e-9);
  ASSERT_EQ(hand.fingertips.size(), 4u);
  // No names say which is the thumb here; its chain is the one at joint 12.
  EXPECT_EQ(hand.fingertips[0].finger, "thumb");
  EXPECT_EQ(hand.fingertips[0].body, "link_15.0_tip");
  // The visual STL meshes came in through package:// URIs.
  EXPECT_GE(hand.files.size(), 10u);
  EXPECT_GT(hand.contact_candidates.size(), 0u);
}

TEST(HandModelTest, MenagerieHandsLoad) {
  GD_REQUIRE_SHARED_DATA();
  const auto dir = gd::testing::SharedDataDir() / "hands/menagerie";
  const HandModel allegro = LoadHand((dir / "wonik_allegro/right_hand.xml").string());
  EXPECT_EQ(allegro.joints.size(), 16u);
  EXPECT_EQ(allegro.fingertips.size(), 4u);
  const HandModel shadow = LoadHand((dir / "shadow_hand/right_hand.xml").string());
  EXPECT_EQ(shadow.root_body, "rh_forearm");
  EXPECT_EQ(shadow.joints.size(), 24u);
  EXPECT_EQ(Fingers(shadow),
            (std::vector<std::string>{"thumb", "index", "middle", "ring", "little"}));
  const HandModel gripper = LoadHand((dir / "robotiq_2f85/2f85.xml").string());
  EXPECT_EQ(gripper.joints.size(), 8u);
}

TEST(HandModelTest, BuiltinHandsLoad) {
  for (const std::string& name : gd::assets::BuiltinHandNames()) {
    SCOPED_TRACE(name);
    const HandModel hand = LoadHand(name);
    EXPECT_EQ(hand.source, "builtin:" + name);
    EXPECT_FALSE(hand.joints.empty());
    EXPECT_GE(hand.fingertips.size(), 2u);
    EXPECT_TRUE(hand.files.empty());  // primitives only: no external files
  }
  EXPECT_EQ(LoadHand("allegro").joints.size(), 16u);
  EXPECT_EQ(LoadHand("shadow").joints.size(), 22u);
  EXPECT_EQ(Fingers(LoadHand("shadow")),
            (std::vector<std::string>{"thumb", "index", "middle", "ring", "little"}));
}

TEST(HandModelTest, UrdfMimicJointBecomesAnEquality) {
  gd::testing::ScratchDir dir("hand");
  gd::testing::WriteFile(dir.path() / "jaw.urdf", R"(<robot name="jaw">
  <link name="base"><collision><geometry><box size="0.1 0.02 0.02"/></geometry></collision></link>
  <link name="left"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <link name="right"><collision><origin xyz="0 0 0.02"/><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>
  <joint name="left_slide" type="prismatic"><parent link="base"/><child link="left"/>
    <origin xyz="-0.03 0 0.01"/><axis xyz="1 0 0"/><limit lower="0" upper="0.025" effort="10" velocity="1"/></joint>
  <joint name="right_slide" type="prismatic"><parent link="base"/><child link="right"/>
    <origin xyz="0.03 0 0.01"/><axis xyz="-1 0 0"/><limit lower="0" upper="0.025" effort="10" velocity="1"/>
    <mimic joint="left_slide" multiplier="1" offset="0"/></joint>
</robot>)");
  const HandModel hand = LoadHand((dir.path() / "jaw.urdf").string());
  ASSERT_EQ(hand.joints.size(), 2u);
  EXPECT_TRUE(hand.joints[0].is_slide);
  EXPECT_NE(hand.mjcf.find("polycoef"), std::string::npos);
  // The equality holds in simulation: drive the left jaw, the right follows.
  gd::assets::ModelPtr m = gd::assets::CompileHandAlone(hand);
  EXPECT_EQ(m->neq, 1);
  gd::assets::DataPtr d(mj_makeData(m.get()));
  d->qpos[0] = 0.02;
  for (int i = 0; i < 2000; ++i) {
    d->qpos[0] = 0.02;
    mj_step(m.get(), d.get());
  }
  EXPECT_NEAR(d->qpos[1], 0.02, 2e-3);
}

TEST(HandModelTest, BadHandFilesAreErrorsNamingTheFile) {
  gd::testing::ScratchDir dir("hand");
  gd::testing::WriteFile(dir.path() / "broken.xml",
                         "<mujoco><worldbody><body name='a'><joint type='hinge' range='0 1'/>"
                         "<geom type='nosuchtype' size='0.1'/></body></worldbody></mujoco>");
  try {
    LoadHand((dir.path() / "broken.xml").string());
    FAIL();
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.xml"), std::string::npos) << e.what();
  }
  // MuJoCo's errors name the line in the user's file, not in the document
  // the loader rewrote (which gains a <compiler> line and moves elements).
  static constexpr char hand_lines[] =
      "<mujoco model='lines'>\n"
      "  <worldbody>\n"
      "    <body name='palm'>\n"
      "      <geom type='box' size='0.05 0.05 0.01'/>\n"
      "      <body name='finger' pos='0 0 0.05'>\n"
      "        <joint name='j1' type='hinge' axis='1 0 0' range='0 1' {}/>\n"
      "        <geom type='capsule' size='0.01' fromto='0 0 0 0 0 0.05' {}/>\n"
      "      </body>\n"
      "    </body>\n"
      "  </worldbody>\n"
      "</mujoco>\n";
  const std::pair<std::string, std::string> line_cases[] = {
      {fmt::format(hand_lines, "ref='abc'", ""), "Element 'joint', line 6\n"},
      {fmt::format(hand_lines, "", "material='nosuch'"), "line 7, column"},
  };
  for (const auto& [text, expected] : line_cases) {
    gd::testing::WriteFile(dir.path() / "lines.xml", text);
    try {
      LoadHand((dir.path() / "lines.xml").string());
      ADD_FAILURE() << "accepted " << text;
    } catch (const gd::InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("lines.xml: MuJoCo could not compile the model"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr(expected));
    }
  }
  gd::testing::WriteFile(
      dir.path() / "two_roots.xml",
      "<mujoco><worldbody><body name='a'><geom size='0.1'/></body><body name='b'><geom size='0.1'/>"
      "</body></worldbody></mujoco>");
  EXPECT_THROW(LoadHand((dir.path() / "two_roots.xml").string()), gd::InputError);
  gd::testing::WriteFile(dir.path() / "notxml.xml", "<mujoco><worldbody>");
  EXPECT_THROW(LoadHand((dir.path() / "notxml.xml").string()), gd::InputError);
  EXPECT_THROW(LoadHand("no-such-hand"), gd::InputError);

  // A URDF joint whose parent is its own child: urdfdom drops the link; we refuse.
  const std::string links =
      R"(<link name="base"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="f"><collision><geometry><box size="0.01 0.01 0.04"/></geometry></collision></link>)";
  gd::testing::WriteFile(dir.path() / "loop.urdf", R"(<robot name="loop">)" + links + R"(
  <joint name="j0" type="revolute"><parent link="base"/><child link="f"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j1" type="revolute"><parent link="f"/><child link="f"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  try {
    LoadHand((dir.path() / "loop.urdf").string());
    FAIL() << "a joint from a link to itself was accepted";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("loop.urdf: joint 'j1': its parent and child are both "
                                         "link 'f'"),
              std::string::npos)
        << e.what();
  }
  // Malformed XML in a URDF: the line is named.
  gd::testing::WriteFile(dir.path() / "cut.urdf", "<robot name=\"cut\">\n" + links + "\n<joint>\n");
  try {
    LoadHand((dir.path() / "cut.urdf").string());
    FAIL() << "a cut URDF was accepted";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.urdf: line "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed XML"), std::string::npos) << e.what();
  }
}

TEST(HandModelTest, JointsFromNamedUsesAliases) {
  const HandModel hand = LoadHand("shadow");
  const std::vector<double> q =
      hand.JointsFromNamed({{"robot0:FFJ2", 0.5}, {"robot0:THJ0", -0.2}}, "dexgraspnet");
  EXPECT_DOUBLE_EQ(q[hand.JointIndex("FFJ2")], 0.5);
  EXPECT_DOUBLE_EQ(q[hand.JointIndex("THJ0")], -0.2);
  EXPECT_THROW(hand.JointsFromNamed({{"robot0:XXJ9", 0.1}}, "dexgraspnet"), gd::InputError);
}

}  // namespace
