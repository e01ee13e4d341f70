#include "assets/imported_grasps.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/test_support.h"

namespace {

using gd::assets::ImportedGrasp;
using gd::assets::ReadImportedGrasps;
using gd::testing::InputErrorOf;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;
using ::testing::HasSubstr;

TEST(ImportedGrasps, ReadsPosesAndJointsAndPicksTheSeedsThenTheBestLine) {
  ScratchDir dir("imported");
  WriteFile(
      dir.path() / "g.jsonl",
      R"({"object": "mug", "task": "drink", "hand": "allegro", "pose": [0.1, 0, 0.2, 0, 0, 0, 1], "joints": {"joint_0.0": 0.3}, "score": 0.2}

{"object": "mug", "task": "drink", "hand": "allegro", "pose": [0.3, 0, 0, 1, 0, 0, 0], "joints": {}, "score": 0.9}
{"object": "mug", "task": "drink", "hand": "allegro", "pose": [0.5, 0, 0, 1, 0, 0, 0], "joints": {}, "seed_index": 1}
{"object": "mug", "hand": "shadow", "pose": [0, 0, 0, 1, 0, 0, 0], "joints": {"FFJ3": 1}}
)");
  const std::vector<ImportedGrasp> grasps = ReadImportedGrasps(dir.path() / "g.jsonl");
  ASSERT_EQ(grasps.size(), 4u);
  EXPECT_EQ(grasps[1].line, 3);
  // qz = 1: a half turn about z.
  EXPECT_TRUE(
      grasps[0].X_OR.linear().isApprox(Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()));
  EXPECT_EQ(grasps[0].joints, (std::vector<std::pair<std::string, double>>{{"joint_0.0", 0.3}}));
  auto x_of = [&](int seed) {
    return gd::assets::FindImportedGrasp(grasps, "mug", "drink", "allegro", seed)
        ->X_OR.translation()
        .x();
  };
  EXPECT_DOUBLE_EQ(x_of(0), 0.3);  // the best score
  EXPECT_DOUBLE_EQ(x_of(1), 0.5);  // the seed's own line
  EXPECT_EQ(gd::assets::FindImportedGrasp(grasps, "mug", "drink", "shadow", 0), nullptr);
  EXPECT_NE(gd::assets::FindImportedGrasp(grasps, "mug", "", "shadow", 0), nullptr);
  // What the writer writes, the reader reads back.
  WriteFile(dir.path() / "back.jsonl", gd::assets::ImportedGraspLine(grasps[0]) + "\n");
  const ImportedGrasp back = ReadImportedGrasps(dir.path() / "back.jsonl")[0];
  EXPECT_TRUE(back.X_OR.isApprox(grasps[0].X_OR, 1e-12));
  EXPECT_EQ(back.joints, grasps[0].joints);
  EXPECT_EQ(back.score, grasps[0].score);
}

TEST(ImportedGrasps, ABadLineIsRefusedNamingTheFileLineAndKey) {
  ScratchDir dir("imported-bad");
  const std::string good =
      R"({"object": "mug", "hand": "allegro", "pose": [0, 0, 0, 1, 0, 0, 0], "joints": {}})";
  auto error_of = [&](const std::string& second_line) {
    WriteFile(dir.path() / "bad.jsonl", good + "\n" + second_line + "\n");
    return InputErrorOf([&] { ReadImportedGrasps(dir.path() / "bad.jsonl"); });
  };
  EXPECT_THAT(
      error_of(R"({"object": "mug", "hand": "allegro", "pose": [0, 0, 0, 1, 0, 0], "joints": {}})"),
      HasSubstr("bad.jsonl: line 2: key 'pose': expected 7 numbers"));
  EXPECT_THAT(
      error_of(
          R"({"object": "mug", "hand": "allegro", "pose": [0, 0, 0, 2, 0, 0, 0], "joints": {}})"),
      HasSubstr("line 2: key 'pose': the quaternion has norm 2.000000"));
  EXPECT_THAT(
      error_of(
          R"({"object": "mug", "hand": "allegro", "pose": [0, 0, 0, 1, 0, 0, 0], "joints": {"a": "x"}})"),
      HasSubstr("line 2: key 'joints.a': expected a finite number, found \"x\""));
  EXPECT_THAT(error_of(R"({"hand": "allegro", "pose": [0, 0, 0, 1, 0, 0, 0], "joints": {}})"),
              HasSubstr("line 2: key 'object': missing"));
  EXPECT_THAT(
      error_of(
          R"({"object": "mug", "hand": "allegro", "pose": [0, 0, 0, 1, 0, 0, 0], "joints": {}, "qpos": 1})"),
      HasSubstr("line 2: key 'qpos': unknown key"));
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("line 2: expected a JSON object"));
  EXPECT_THAT(error_of("{\"object\": "), HasSubstr("line 2: expected one JSON object per line"));
}

}  // namespace
