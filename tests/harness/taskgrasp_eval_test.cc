#include "harness/taskgrasp_eval.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "results/run_store.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

// One object, two tasks, 25 candidate grasps; task "pour" has positive 5,
// "handover" positive 7; both pairs in fold 0's test split of mode t.
class TaskGraspEvalTest : public ::testing::Test {
 protected:
  TaskGraspEvalTest() : dir_("taskgrasp-eval"), root_(dir_.path() / "taskgrasp") {
    std::vector<double> identity(16, 0.0);
    for (int i = 0; i < 4; ++i) identity[5 * i] = 1;
    std::string test;
    for (int id = 0; id < 25; ++id) {
      std::vector<double> pose = identity;
      pose[3] = 0.01 * id;  // distinct positions along x
      gd::testing::WriteFile(root_ / "scans/001_mug/grasps" / std::to_string(id) / "grasp.npy",
                             gd::testing::NpyF8("(4, 4)", pose));
      test += fmt::format("001_mug-{}-pour:{}\n", id, id == 5 ? 1 : -1);
      test += fmt::format("001_mug-{}-handover:{}\n", id, id == 7 ? 1 : 0);
    }
    gd::testing::WriteFile(root_ / "splits_final/t/0/test_split.txt", test);
    gd::testing::WriteFile(root_ / "splits_final/t/0/val_split.txt", "");
    gd::testing::WriteFile(root_ / "splits_final/t/0/train_split.txt", "");
  }
  nlohmann::ordered_json Eval(const std::string& predictions, const std::string& name) {
    gd::testing::WriteFile(dir_.path() / (name + ".jsonl"), predictions);
    return gd::harness::RunTaskGraspEval(
        {root_, 't', 0, dir_.path() / (name + ".jsonl"), "", dir_.path() / ("out-" + name)});
  }
  gd::testing::ScratchDir dir_;
  fs::path root_;
};

TEST_F(TaskGraspEvalTest, WritesARunFolderWithOneTrialPerSample) {
  const auto oracle = Eval(R"({"object": "001_mug", "task": "pour", "grasp_id": 5}
{"object": "001_mug", "task": "handover", "pose": [1,0,0,0.0701, 0,1,0,0, 0,0,1,0, 0,0,0,1]}
)",
                           "oracle");
  ASSERT_EQ(oracle["rows"].size(), 1u);
  EXPECT_EQ(oracle["rows"][0]["split"], "t_split_0");
  EXPECT_EQ(oracle["rows"][0]["method"], "oracle");
  EXPECT_EQ(oracle["rows"][0]["n"], 2);
  EXPECT_EQ(oracle["rows"][0]["success"], 1.0);

  // A wrong choice, and a sample with no prediction: both count as failures.
  const auto wrong = Eval(R"({"object": "001_mug", "task": "pour", "grasp_id": 6}
{"object": "002_cup", "task": "pour", "grasp_id": 1}
)",
                          "wrong");
  EXPECT_EQ(wrong["rows"][0]["success"], 0.0);
  EXPECT_EQ(wrong["rows"][0]["outcomes"]["missing_prediction"], 1);
  const auto report =
      nlohmann::json::parse(gd::testing::ReadFile(dir_.path() / "out-wrong/taskgrasp_report.json"));
  EXPECT_EQ(report["unknown"].size(), 1u);
  EXPECT_EQ(report["missing"].size(), 1u);
  const auto records =
      gd::results::RunStore::Open(dir_.path() / "out-wrong/results.sqlite").LoadAll();
  ASSERT_EQ(records.size(), 2u);
}

}  // namespace
