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
    return gd::assets::FindImportedGrasp(grasps, "mug", "drink", "allegro", seed, 1)
        ->X_OR.translation()
        .x();
  };
  EXPECT_DOUBLE_EQ(x_of(0), 0.3);  // the best score
  EXPECT_DOUBLE_EQ(x_of(1), 0.5);  // the seed's own line
  EXPECT_EQ(gd::assets::FindImportedGrasp(grasps, "cup", "drink", "shadow", 0, 1), nullptr);
  EXPECT_EQ(gd::assets::FindImportedGrasp(grasps, "mug", "drink", "robotiq-2f85", 0, 1), nullptr);
  // A line without a task is a task-free method's: for every task.
  EXPECT_NE(gd::assets::FindImportedGrasp(grasps, "mug", "drink", "shadow", 0, 1), nullptr);
  // What the writer writes, the reader reads back.
  WriteFile(dir.path() / "back.jsonl", gd::assets::ImportedGraspLine(grasps[0]) + "\n");
  const ImportedGrasp back = ReadImportedGrasps(dir.path() / "back.jsonl")[0];
  EXPECT_TRUE(back.X_OR.isApprox(grasps[0].X_OR, 1e-12));
  EXPECT_EQ(back.joints, grasps[0].joints);
  EXPECT_EQ(back.score, grasps[0].score);
}

TEST(ImportedGrasps, CandidateIdsAnyHandAndScalesMatchTheirUnits) {
  ScratchDir dir("imported-ids");
  WriteFile(dir.path() / "g.jsonl",
            R"({"object": "003_pan", "task": "pour", "grasp_id": 7, "score": 0.4}
{"object": "003_pan", "task": "pour", "grasp_id": 9, "score": 0.8}
{"object": "core-mug-1", "hand": "allegro", "pose": [0.1, 0, 0, 1, 0, 0, 0], "joints": {}, "scale": 0.06}
{"object": "core-mug-1", "hand": "allegro", "pose": [0.2, 0, 0, 1, 0, 0, 0], "joints": {}, "scale": 0.1}
)");
  const std::vector<ImportedGrasp> grasps = ReadImportedGrasps(dir.path() / "g.jsonl");
  const ImportedGrasp* pan =
      gd::assets::FindImportedGrasp(grasps, "003_pan", "pour", "robotiq-2f85", 0, 1);
  ASSERT_NE(pan, nullptr);  // no hand: any hand's
  EXPECT_EQ(pan->grasp_id, 9);
  EXPECT_DOUBLE_EQ(gd::assets::FindImportedGrasp(grasps, "core-mug-1", "", "allegro", 0, 0.1)
                       ->X_OR.translation()
                       .x(),
                   0.2);
  EXPECT_EQ(gd::assets::FindImportedGrasp(grasps, "core-mug-1", "", "allegro", 0, 0.08), nullptr);
  WriteFile(dir.path() / "back.jsonl", gd::assets::ImportedGraspLine(*pan) + "\n" +
                                           gd::assets::ImportedGraspLine(grasps[2]) + "\n");
  const std::vector<ImportedGrasp> back = ReadImportedGrasps(dir.path() / "back.jsonl");
  EXPECT_EQ(back[0].grasp_id, 9);
  EXPECT_TRUE(back[0].hand.empty());
  EXPECT_EQ(back[1].scale, 0.06);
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
  EXPECT_THAT(
      error_of(R"({"object": "mug", "grasp_id": 3, "pose": [0, 0, 0, 1, 0, 0, 0]})"),
      HasSubstr("line 2: key 'grasp_id': a line gives a candidate's grasp_id or a pose, not both"));
  EXPECT_THAT(error_of(R"({"object": "mug", "grasp_id": -1})"),
              HasSubstr("line 2: key 'grasp_id': expected a candidate id"));
  EXPECT_THAT(error_of(R"({"object": "mug", "grasp_id": 1, "scale": 0})"),
              HasSubstr("line 2: key 'scale': expected a positive number"));
  EXPECT_THAT(error_of("[1, 2]"), HasSubstr("line 2: expected a JSON object"));
  EXPECT_THAT(error_of("{\"object\": "), HasSubstr("line 2: expected one JSON object per line"));
}

}  // namespace
