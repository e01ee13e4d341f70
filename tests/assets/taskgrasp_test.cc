#include "assets/taskgrasp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::InputError;
using gd::assets::TaskGraspDataset;
using gd::assets::TaskGraspSplitPart;
using gd::assets::TaskGraspStage1Label;
using gd::testing::InputErrorOf;
using gd::testing::NpyF8;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;

// A float64 C-order .npy file, format 1.0, as np.save writes it.

std::string Hex(const std::string& hex) {
  std::string out;
  for (size_t i = 0; i < hex.size(); i += 2)
    out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
  return out;
}

// pickle.dumps((None, None, None, {'009_pan': 'saucepan.n.01',
//               '124_paint_roller': 'paint_roller.n.01'}), protocol=2)
const char kMiscPklHex[] =
    "8002284e4e4e7d71002858070000003030395f70616e7101580d000000736175636570616e2e6e2e3031710258"
    "100000003132345f7061696e745f726f6c6c6572710358110000007061696e745f726f6c6c65722e6e2e3031"
    "7104757471052e";

class TaskGraspReaderTest : public ::testing::Test {
 protected:
  TaskGraspReaderTest() : dir_("taskgrasp_reader"), root_(dir_.path() / "taskgrasp") {
    // Two points: mean (2, 3, 4) m, so the centred cloud is ∓(1, 1, 1).
    WriteFile(root_ / "scans/009_pan/fused_pc_clean.npy",
              NpyF8("(2, 6)", {1, 2, 3, 255, 0, 51, 3, 4, 5, 0, 102, 255}));
    WriteFile(root_ / "scans/124_paint_roller/fused_pc_clean.npy",
              NpyF8("(1, 6)", {0, 0, 0, 0, 0, 0}));
    // 90° about z, then 0.1 m along x: row-major 4×4.
    WriteFile(root_ / "scans/009_pan/grasps/3/grasp.npy",
              NpyF8("(4, 4)", {0, -1, 0, 0.1, 1, 0, 0, 0, 0, 0, 1, 0.02, 0, 0, 0, 1}));
    WriteFile(root_ / "scans/009_pan/grasps/4/grasp.npy",
              NpyF8("(4, 4)", {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    WriteFile(root_ / "task1_results.txt",
              "009_pan-pick up-Weak True\n124_paint_roller-paint-False\n");
    WriteFile(root_ / "task2_results.txt",
              "009_pan-3-pick up:1\n124_paint_roller-24-turn on:-2\r\n\n009_pan-0-pour:0\n");
    WriteFile(root_ / "misc.pkl", Hex(kMiscPklHex));
    WriteFile(root_ / "splits_final/o/0/val_split.txt", "124_paint_roller-7-paint:-1\n");
  }

  ScratchDir dir_;
  fs::path root_;
};

TEST_F(TaskGraspReaderTest, CentresTheCloudAndKeepsTheMean) {
  const TaskGraspDataset dataset(root_);
  EXPECT_EQ(dataset.ObjectIds(), (std::vector<std::string>{"009_pan", "124_paint_roller"}));
  const auto cloud = dataset.LoadCloud("009_pan");
  ASSERT_EQ(cloud.points.cols(), 2);
  EXPECT_TRUE(cloud.mean.isApprox(Eigen::Vector3d(2, 3, 4)));
  EXPECT_TRUE(cloud.points.col(0).isApprox(Eigen::Vector3d(-1, -1, -1)));
  EXPECT_TRUE(cloud.points.col(1).isApprox(Eigen::Vector3d(1, 1, 1)));
  EXPECT_TRUE(cloud.colors.col(0).isApprox(Eigen::Vector3d(1, 0, 0.2)));
  EXPECT_TRUE(cloud.colors.col(1).isApprox(Eigen::Vector3d(0, 0.4, 1)));
  EXPECT_TRUE(cloud.point_labels.empty());
}

TEST_F(TaskGraspReaderTest, ReadsPerPointPartLabels) {
  WriteFile(
      root_ / "scans/009_pan/parts.json",
      R"({"schema": 1, "per": "point", "labels": ["handle", "body"], "parts": ["body", "handle"]})");
  const auto cloud = TaskGraspDataset(root_).LoadCloud("009_pan");
  EXPECT_EQ(cloud.point_labels, (std::vector<std::string>{"handle", "body"}));
  EXPECT_EQ(cloud.part_names, (std::vector<std::string>{"body", "handle"}));

  WriteFile(root_ / "scans/009_pan/parts.json",
            R"({"schema": 1, "per": "point", "labels": ["handle"]})");
  const std::string error = InputErrorOf([&] { TaskGraspDataset(root_).LoadCloud("009_pan"); });
  EXPECT_NE(error.find("parts.json"), std::string::npos) << error;
  EXPECT_NE(error.find("one label per point (2), found 1"), std::string::npos) << error;
}

TEST_F(TaskGraspReaderTest, LoadsAnOptionalMeshIntoTheCentredFrame) {
  const TaskGraspDataset dataset(root_);
  const auto cloud = dataset.LoadCloud("009_pan");
  EXPECT_FALSE(dataset.LoadMesh("009_pan", cloud.mean).has_value());
  WriteFile(root_ / "scans/009_pan/mesh.obj",
            "o convex_0\nv 2 3 4\nv 3 3 4\nv 2 4 4\nv 2 3 5\n"
            "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  WriteFile(root_ / "scans/009_pan/mesh_parts.json",
            R"({"schema": 1, "per": "piece", "labels": ["handle"]})");
  const auto mesh = dataset.LoadMesh("009_pan", cloud.mean);
  ASSERT_TRUE(mesh.has_value());
  ASSERT_EQ(mesh->pieces.size(), 1u);
  // The scan-frame vertex (2, 3, 4) is the cloud's mean: O's origin.
  EXPECT_TRUE(mesh->pieces[0].vertices.col(0).isZero(1e-12));
  EXPECT_EQ(mesh->piece_labels, (std::vector<std::string>{"handle"}));
}

TEST_F(TaskGraspReaderTest, ReadsTaskPartsAndNamesTheBadKey) {
  EXPECT_TRUE(TaskGraspDataset(root_).TaskParts().empty());
  WriteFile(root_ / "task_parts.json",
            R"({"schema": 1, "objects": {"009_pan": {"pick up": "handle", "pour": "body"}}})");
  const auto parts = TaskGraspDataset(root_).TaskParts();
  EXPECT_EQ(parts.at("009_pan").at("pick up"), "handle");
  EXPECT_EQ(parts.at("009_pan").at("pour"), "body");
  WriteFile(root_ / "task_parts.json", R"({"schema": 1, "objects": {"009_pan": {"pour": 3}}})");
  const std::string error = InputErrorOf([&] { TaskGraspDataset(root_).TaskParts(); });
  EXPECT_NE(error.find("task_parts.json: key 'objects.009_pan.pour': expected a part name"),
            std::string::npos)
      << error;
  // A schema of the wrong JSON type is a bad schema, not a JSON type error.
  WriteFile(root_ / "task_parts.json", R"({"schema": "1", "objects": {}})");
  const std::string schema_error = InputErrorOf([&] { TaskGraspDataset(root_).TaskParts(); });
  EXPECT_NE(schema_error.find("task_parts.json: expected {\"schema\": 1"), std::string::npos)
      << schema_error;
}

TEST_F(TaskGraspReaderTest, LoadsGraspPoses) {
  const TaskGraspDataset dataset(root_);
  const Eigen::Isometry3d X_OG = dataset.LoadGrasp("009_pan", 3);
  EXPECT_TRUE(X_OG.translation().isApprox(Eigen::Vector3d(0.1, 0, 0.02)));
  // The approach axis (+x of the gripper) points along the object's +y.
  EXPECT_TRUE((X_OG.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  const std::string error = InputErrorOf([&] { dataset.LoadGrasp("009_pan", 4); });
  EXPECT_NE(error.find("grasps/4/grasp.npy: expected a rigid"), std::string::npos) << error;
}

TEST_F(TaskGraspReaderTest, ParsesLabelsWithSpacesInTaskNames) {
  const TaskGraspDataset dataset(root_);
  const auto labels = dataset.Labels();
  ASSERT_EQ(labels.size(), 3u);
  EXPECT_EQ(labels[0].object, "009_pan");
  EXPECT_EQ(labels[0].grasp_id, 3);
  EXPECT_EQ(labels[0].task, "pick up");
  EXPECT_TRUE(labels[0].positive());
  EXPECT_EQ(labels[1].object, "124_paint_roller");
  EXPECT_EQ(labels[1].grasp_id, 24);
  EXPECT_EQ(labels[1].task, "turn on");
  EXPECT_EQ(labels[1].label, -2);
  EXPECT_FALSE(labels[1].positive());
  EXPECT_EQ(labels[2].label, 0);
  EXPECT_FALSE(labels[2].positive());

  const auto stage1 = dataset.Stage1();
  ASSERT_EQ(stage1.size(), 2u);
  EXPECT_EQ(stage1[0].task, "pick up");
  EXPECT_EQ(stage1[0].label, TaskGraspStage1Label::kWeakTrue);
  EXPECT_EQ(stage1[1].label, TaskGraspStage1Label::kFalse);
}

TEST_F(TaskGraspReaderTest, MalformedLinesNameFileAndLine) {
  const TaskGraspDataset dataset(root_);
  // The blank line 2 still counts.
  WriteFile(root_ / "task2_results.txt", "009_pan-3-pick up:1\n\n009_pan-x-pour:1\n");
  std::string error = InputErrorOf([&] { dataset.Labels(); });
  EXPECT_NE(error.find("task2_results.txt:3: "), std::string::npos) << error;
  EXPECT_NE(error.find("'009_pan-x-pour:1'"), std::string::npos) << error;

  WriteFile(root_ / "task2_results.txt", "009_pan-3-pick up:2\n");
  error = InputErrorOf([&] { dataset.Labels(); });
  EXPECT_NE(error.find("task2_results.txt:1: "), std::string::npos) << error;
  EXPECT_NE(error.find("label 1, -1, 0 or -2"), std::string::npos) << error;

  WriteFile(root_ / "task2_results.txt", "009_pan-3-pick-up:1\n");  // a '-' in the task
  error = InputErrorOf([&] { dataset.Labels(); });
  EXPECT_NE(error.find("task2_results.txt:1: "), std::string::npos) << error;

  WriteFile(root_ / "task1_results.txt", "009_pan-pour-True\n009_pan-pour-Maybe\n");
  error = InputErrorOf([&] { dataset.Stage1(); });
  EXPECT_NE(error.find("task1_results.txt:2: "), std::string::npos) << error;
}

TEST_F(TaskGraspReaderTest, ReadsWordNetClassesFromMiscPkl) {
  const TaskGraspDataset dataset(root_);
  EXPECT_EQ(dataset.ClassOf("009_pan"), "saucepan.n.01");
  EXPECT_EQ(dataset.WordNetClasses().size(), 2u);
  const std::string error = InputErrorOf([&] { dataset.ClassOf("001_mug"); });
  EXPECT_NE(error.find("misc.pkl: no WordNet class for object '001_mug'"), std::string::npos)
      << error;
}

TEST_F(TaskGraspReaderTest, LoadsSplitFiles) {
  const TaskGraspDataset dataset(root_);
  const auto val = dataset.LoadSplit('o', 0, TaskGraspSplitPart::kVal);
  ASSERT_EQ(val.size(), 1u);
  EXPECT_EQ(val[0].grasp_id, 7);
  EXPECT_EQ(val[0].task, "paint");
  EXPECT_NE(InputErrorOf([&] { dataset.LoadSplit('x', 0, TaskGraspSplitPart::kVal); }), "");
  EXPECT_NE(InputErrorOf([&] { dataset.LoadSplit('o', 4, TaskGraspSplitPart::kVal); }), "");
}

TEST(TaskGraspReader, RefusesAFolderWithoutScans) {
  ScratchDir dir("taskgrasp_empty");
  EXPECT_NE(InputErrorOf([&] { TaskGraspDataset dataset(dir.path()); }).find("'scans/'"),
            std::string::npos);
}

}  // namespace
