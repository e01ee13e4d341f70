#include "assets/dexgraspnet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "assets/error.h"
#include "assets/object_task.h"
#include "tests/support/test_support.h"

namespace {

using gd::assets::DexGraspNetDataset;
using gd::assets::GraspRecord;
using gd::assets::PyValue;

PyValue Str(const char* s) { return PyValue::Str(s); }

PyValue Record(std::vector<std::pair<std::string, double>> qpos, double scale,
               std::vector<std::pair<std::string, PyValue>> extra = {}) {
  PyValue::DictEntries q, r;
  for (auto& [k, v] : qpos) q.emplace_back(PyValue::Str(k), PyValue::Float(v));
  r.emplace_back(Str("qpos"), PyValue::Dict(q));
  r.emplace_back(Str("scale"), PyValue::Float(scale));
  for (auto& [k, v] : extra) r.emplace_back(PyValue::Str(k), v);
  return PyValue::Dict(r);
}

std::vector<std::pair<std::string, double>> Wrist(double tx, double ty, double tz, double rx,
                                                  double ry, double rz) {
  return {{"WRJTx", tx}, {"WRJTy", ty}, {"WRJTz", tz}, {"WRJRx", rx}, {"WRJRy", ry}, {"WRJRz", rz}};
}

TEST(DexGraspNetTest, SampleObjectsAndRecords) {
  GD_REQUIRE_SHARED_DATA();
  const DexGraspNetDataset dataset(gd::testing::SharedDataDir() / "dexgraspnet_sample");
  const std::vector<std::string> codes = dataset.ObjectCodes();
  ASSERT_EQ(codes.size(), 3u);
  const std::map<std::string, std::pair<size_t, size_t>> expected = {
      {"core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03", {27, 246}},
      {"ddg-gd_banana_poisson_002", {4, 205}},
      {"sem-Bottle-437678d4bc6be981c8724d5673a063a6", {5, 248}}};
  const std::set<double> scales = {0.06, 0.08, 0.1, 0.12, 0.15};
  for (const std::string& code : codes) {
    SCOPED_TRACE(code);
    ASSERT_TRUE(expected.count(code));
    const gd::assets::DexGraspNetObject object = dataset.LoadObject(code);
    EXPECT_EQ(object.pieces.size(), expected.at(code).first);
    // Normalised to about the unit sphere (radius 1/1.03).
    double radius = 0;
    for (const auto& piece : object.pieces)
      radius = std::max(radius, piece.vertices.colwise().norm().maxCoeff());
    EXPECT_GT(radius, 0.9);
    EXPECT_LT(radius, 1.0);
    const std::vector<GraspRecord> grasps = dataset.LoadGrasps(code);
    EXPECT_EQ(grasps.size(), expected.at(code).second);
    for (const GraspRecord& g : grasps) {
      EXPECT_TRUE(g.invalid_reason.empty()) << g.invalid_reason;
      // Stored as float32 widened to double: 0.06 reads 0.05999999542.
      EXPECT_TRUE(std::any_of(scales.begin(), scales.end(), [&](double s) {
        return std::abs(s - g.scale) < 1e-7;
      })) << g.scale;
      EXPECT_EQ(g.joints.size(), 22u);
      EXPECT_EQ(g.joints.front().first, "robot0:FFJ3");
      EXPECT_FALSE(g.pre_validation);
      EXPECT_TRUE(g.X_OR.linear().isUnitary(1e-9));
      // The palm sits within reach of an object of radius ~scale.
      EXPECT_LT(g.X_OR.translation().norm(), 0.5);
    }
  }
}

TEST(DexGraspNetTest, EulerAnglesAreStaticXyz) {
  const double x = 0.3, y = -0.7, z = 1.1;
  const Eigen::Matrix3d R = gd::assets::RotationFromStaticXyz(x, y, z);
  auto Rx = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
  };
  auto Ry = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
  };
  auto Rz = [](double a) {
    return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  };
  EXPECT_TRUE(R.isApprox(Rz(z) * Ry(y) * Rx(x), 1e-12));
  EXPECT_FALSE(R.isApprox(Rx(x) * Ry(y) * Rz(z), 1e-3));
  // A quarter turn about z takes x to y.
  EXPECT_TRUE((gd::assets::RotationFromStaticXyz(0, 0, M_PI / 2) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d::UnitY()));
}

TEST(DexGraspNetTest, PreValidationAndAllegroRecords) {
  auto qpos = Wrist(0.1, 0.2, 0.3, 0, 0, M_PI / 2);
  for (int i = 0; i < 16; ++i) qpos.emplace_back("joint_" + std::to_string(i) + ".0", 0.01 * i);
  const GraspRecord g = gd::assets::ParseGraspRecord(
      Record(qpos, 0.08,
             {{"qpos_st", Record(Wrist(0, 0, 0, 0, 0, 0), 1).At("qpos")},
              {"E_pen", PyValue::Float(0.0004)},
              {"energy", PyValue::Float(1.5)}}),
      3, "test");
  EXPECT_TRUE(g.invalid_reason.empty());
  EXPECT_TRUE(g.pre_validation);
  EXPECT_DOUBLE_EQ(g.energies.at("E_pen"), 0.0004);
  EXPECT_DOUBLE_EQ(g.energies.at("energy"), 1.5);
  ASSERT_EQ(g.joints.size(), 16u);
  EXPECT_EQ(g.joints[15].first, "joint_15.0");
  EXPECT_DOUBLE_EQ(g.joints[15].second, 0.15);
  EXPECT_TRUE(g.X_OR.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_DOUBLE_EQ(g.scale, 0.08);
}

TEST(DexGraspNetTest, BadRecordsAreMarkedNotFatal) {
  auto qpos = Wrist(0, 0, 0, 0, 0, 0);
  qpos.emplace_back("robot0:FFJ3", std::nan(""));
  const GraspRecord nan = gd::assets::ParseGraspRecord(Record(qpos, 0.1), 0, "f.npy: record 0");
  EXPECT_NE(nan.invalid_reason.find("robot0:FFJ3"), std::string::npos) << nan.invalid_reason;
  auto missing = Wrist(0, 0, 0, 0, 0, 0);
  missing.pop_back();
  const GraspRecord no_wrist =
      gd::assets::ParseGraspRecord(Record(missing, 0.1), 1, "f.npy: record 1");
  EXPECT_NE(no_wrist.invalid_reason.find("WRJRz"), std::string::npos) << no_wrist.invalid_reason;
  EXPECT_THROW(gd::assets::ParseGraspRecord(PyValue::Float(1), 2, "f.npy: record 2"),
               gd::InputError);
}

}  // namespace

namespace {

// tasks.json beside parts.json, in an annotation folder kept apart from the
// tree: what it holds, and what it refuses by file and key.
TEST(ObjectTasksTest, TheSampleAnnotationsGiveTasksOnLabelledParts) {
  GD_REQUIRE_SHARED_DATA();
  const gd::assets::DexGraspNetDataset dataset(
      gd::testing::SharedDataDir() / "dexgraspnet_sample",
      std::filesystem::path(GD_SOURCE_DIR) / "benchmarks/annotations/dexgraspnet_sample");
  const gd::assets::DexGraspNetObject mug =
      dataset.LoadObject("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03");
  ASSERT_TRUE(mug.tasks);
  EXPECT_EQ(mug.tasks->category, "mug");
  EXPECT_DOUBLE_EQ(mug.tasks->scale, 0.1);
  ASSERT_EQ(mug.tasks->tasks.size(), 2u);
  EXPECT_EQ(mug.tasks->tasks[0].part, "handle");
  // The handle is the four thin pieces of the loop below the body (regions.yaml).
  std::vector<int> handle;
  for (size_t i = 0; i < mug.piece_labels.size(); ++i)
    if (mug.piece_labels[i] == "handle") handle.push_back(static_cast<int>(i));
  EXPECT_EQ(handle, (std::vector<int>{3, 22, 23, 24}));
  // Without the annotation folder the tree alone has neither.
  const gd::assets::DexGraspNetObject bare =
      gd::assets::DexGraspNetDataset(gd::testing::SharedDataDir() / "dexgraspnet_sample")
          .LoadObject("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03");
  EXPECT_FALSE(bare.tasks);
  EXPECT_TRUE(bare.piece_labels.empty());
}

TEST(ObjectTasksTest, BadFilesNameTheFileAndKey) {
  gd::testing::ScratchDir dir("tasks-json");
  const auto path = dir.path() / "tasks.json";
  auto error = [&](const std::string& text, const std::vector<std::string>& parts = {}) {
    gd::testing::WriteFile(path, text);
    try {
      gd::assets::ReadObjectTasks(path, parts);
    } catch (const gd::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(
      error(R"({"schema": 1, "category": "mug", "tasks": [{"task": "drink", )"
            R"("instruction": "Drink.", "part": "spout"}]})",
            {"handle", "body"}),
      ::testing::AllOf(::testing::HasSubstr(path.string()), ::testing::HasSubstr("tasks[0].part"),
                       ::testing::HasSubstr("'spout' is not one of the object's parts")));
  EXPECT_THAT(error(R"({"schema": 1, "category": "mug", "tasks": [{"task": "drink"}]})"),
              ::testing::HasSubstr("key 'tasks[0].instruction'"));
  EXPECT_THAT(error(R"({"schema": 1, "category": "mug", "scale": 0, "tasks": []})"),
              ::testing::HasSubstr("key 'scale': expected a number > 0"));
  EXPECT_THAT(error(R"({"schema": 1, "category": "mug", "taks": []})"),
              ::testing::HasSubstr("unknown key 'taks'"));
  EXPECT_THAT(error("{"), ::testing::HasSubstr("malformed JSON"));
}

}  // namespace
