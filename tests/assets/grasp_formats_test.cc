// Other methods' published grasp outputs, written here as their code writes
// them (json.dump, pickle.dump of NumPy arrays, np.savez, np.save by Debian's
// Python), read back as imported-grasp lines; the expected poses come from
// the angles the files were made from, not from the readers' formulas.

#include "assets/grasp_formats.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::assets::FindGraspFormat;
using gd::assets::GraspFormatOptions;
using gd::assets::GraspFormatResult;
using gd::assets::ImportedGrasp;
using gd::testing::InputErrorOf;
using gd::testing::ScratchDir;
using ::testing::HasSubstr;

using gd::testing::kPython;

// Runs `code` (after `import json, pickle, numpy as np`) in `dir`.
void RunPython(const fs::path& dir, const std::string& code) {
  const fs::path script = dir / "writer.py", log = dir / "writer.log";
  gd::testing::WriteFile(script, "import json, pickle, os\nimport numpy as np\n" + code);
  const std::string command = fmt::format("cd '{}' && {} '{}' 2> '{}'", dir.string(), kPython,
                                          script.string(), log.string());
  ASSERT_EQ(std::system(command.c_str()), 0) << gd::testing::ReadFile(log);
}

GraspFormatResult Read(const std::string& format, const fs::path& path,
                       const GraspFormatOptions& options = {}) {
  return FindGraspFormat(format).read(path, options);
}

double Joint(const ImportedGrasp& grasp, const std::string& name) {
  for (const auto& [n, v] : grasp.joints)
    if (n == name) return v;
  ADD_FAILURE() << "no joint " << name;
  return NAN;
}

// A unit cube from `lo` to `lo + side`, as an OBJ.
std::string CubeObj(const Eigen::Vector3d& lo, double side) {
  std::string obj;
  for (int i = 0; i < 8; ++i)
    obj += fmt::format("v {} {} {}\n", lo.x() + side * (i & 1), lo.y() + side * (i >> 1 & 1),
                       lo.z() + side * (i >> 2 & 1));
  obj +=
      "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 "
      "3\nf 2 4 8\nf 2 8 6\n";
  return obj;
}

TEST(GraspFormats, DexGysPosesMoveFromTheBoxCentreToTheMeshFrame) {
  ScratchDir dir("formats-dexgys");
  // An OakInk-like object whose box centre is (0.1, -0.05, 0.02).
  gd::testing::WriteFile(dir.path() / "objects/C10001/mesh.obj", CubeObj({0.08, -0.07, 0.0}, 0.04));
  std::vector<double> v = {0.01, 0.02, 0.15, 0, 0, M_PI / 2};
  for (int j = 0; j < 22; ++j) v.push_back(0.01 * j);
  const std::string prediction = fmt::format("[{}]", fmt::join(v, ", "));
  // raw_results.json: predictions N×1×28; matched_results.json: one 28-vector.
  gd::testing::WriteFile(
      dir.path() / "raw_results.json",
      fmt::format(R"([{{"obj_id": "C10001", "cate_id": "mug", "action_id": 1, "guidance": "Use )"
                  R"(the mug to drink.", "predictions": [[{0}], [{0}]]}},
                     {{"obj_id": "C10001", "cate_id": "mug", "action_id": "4", "guidance": "Hand )"
                  R"(it over.", "predictions": {0}, "targets": {0}}}])",
                  prediction));
  GraspFormatOptions options;
  options.objects = dir.path() / "objects";
  const GraspFormatResult result = Read("dexgys", dir.path() / "raw_results.json", options);
  ASSERT_EQ(result.grasps.size(), 3u);
  const ImportedGrasp& g = result.grasps[0];
  EXPECT_EQ(g.object, "C10001");
  EXPECT_EQ(g.task, "use");
  EXPECT_EQ(result.grasps[2].task, "handover");
  EXPECT_EQ(g.hand, "shadow");
  EXPECT_EQ(result.grasps[1].seed_index, 1);
  EXPECT_LT((g.X_OR.translation() - Eigen::Vector3d(0.11, -0.03, 0.17)).norm(), 1e-7);
  // A quarter turn about z: x goes to y.
  EXPECT_LT((g.X_OR.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  ASSERT_EQ(g.joints.size(), 22u);
  EXPECT_DOUBLE_EQ(Joint(g, "robot0:FFJ3"), 0.0);
  EXPECT_DOUBLE_EQ(Joint(g, "robot0:LFJ4"), 0.12);
  EXPECT_DOUBLE_EQ(Joint(g, "robot0:THJ0"), 0.21);

  EXPECT_THAT(InputErrorOf([&] { Read("dexgys", dir.path() / "raw_results.json"); }),
              HasSubstr("bounding box"));
  v.pop_back();
  gd::testing::WriteFile(
      dir.path() / "bad.json",
      fmt::format(R"([{{"obj_id": "C10001", "action_id": 1, "predictions": [{0}]}},
                     {{"obj_id": "C10001", "action_id": 1, "predictions": [[{1}]]}}])",
                  prediction, fmt::format("[{}]", fmt::join(v, ", "))));
  EXPECT_THAT(InputErrorOf([&] { Read("dexgys", dir.path() / "bad.json", options); }),
              HasSubstr("bad.json: record 1: key 'predictions[0]': expected 28 finite numbers"));
  gd::testing::WriteFile(
      dir.path() / "unknown.json",
      R"([{"obj_id": "C2", "action_id": 1, "predictions": [)" + prediction + "]}]");
  EXPECT_THAT(InputErrorOf([&] { Read("dexgys", dir.path() / "unknown.json", options); }),
              HasSubstr("record 0: obj_id 'C2'"));
}

TEST(GraspFormats, DexDiffuserSixDRotationJointOrderAndScaleBlocks) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("formats-dexdiffuser");
  // sample.py's layout: 5 scale blocks of 2 grasps; R's first two columns as
  // rot_to_orthod6d takes them (R^T's first two rows), joints 0.01 * k.
  RunPython(dir.path(), R"(
c, s = np.cos(0.4), np.sin(0.4)
R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
rows = []
for i in range(10):
    rows.append(np.concatenate([[0.01 * i, -0.02, 0.1], R.T[:2].reshape(6), 0.01 * np.arange(16)]))
qpos = np.array(rows, dtype=np.float32)
qpos[1, 3:9] *= 1.5
qpos[1, 3] += 0.01
res = {'method': 'DexDiffuser', 'desc': 'grasp generation using DexSampler',
       'sample_qpos': {'core-mug-8570d9a8': qpos}, 'scale_list': [0.06] * 40}
with open('res_diffuser.pkl', 'wb') as f:
    pickle.dump(res, f)
bad = dict(res, sample_qpos={'core-mug-8570d9a8': qpos[:, :24]})
with open('bad.pkl', 'wb') as f:
    pickle.dump(bad, f)
)");
  const GraspFormatResult result = Read("dexdiffuser", dir.path() / "res_diffuser.pkl");
  ASSERT_EQ(result.grasps.size(), 10u);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const ImportedGrasp& g = result.grasps[4];
  EXPECT_EQ(g.object, "core-mug-8570d9a8");
  EXPECT_EQ(g.hand, "allegro");
  EXPECT_LT((g.X_OR.linear() - R).norm(), 1e-6);
  EXPECT_NEAR(g.X_OR.translation().x(), 0.04, 1e-7);
  ASSERT_TRUE(g.scale);
  EXPECT_DOUBLE_EQ(*g.scale, 0.1);  // block 2 of 5
  EXPECT_EQ(g.seed_index, 0);
  EXPECT_DOUBLE_EQ(*result.grasps[9].scale, 0.15);
  // Vector position k holds joint order[k]: ring (8-11) first, thumb last.
  EXPECT_NEAR(Joint(g, "joint_8.0"), 0.00, 1e-7);
  EXPECT_NEAR(Joint(g, "joint_0.0"), 0.08, 1e-7);
  EXPECT_NEAR(Joint(g, "joint_12.0"), 0.12, 1e-7);
  // A network's imperfect 6-D output still gives a rotation.
  const Eigen::Matrix3d R1 = result.grasps[1].X_OR.linear();
  EXPECT_LT((R1.transpose() * R1 - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_NEAR(R1.determinant(), 1, 1e-9);
  EXPECT_LT((R1 - R).norm(), 0.02);

  EXPECT_THAT(InputErrorOf([&] { Read("dexdiffuser", dir.path() / "bad.pkl"); }),
              HasSubstr("bad.pkl: sample_qpos['core-mug-8570d9a8']: expected an N×25"));
}

TEST(GraspFormats, UniDexGraspDatasetFolderAndDexGraspNetRecords) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("formats-unidexgrasp");
  // datasetv4.1/<a>/<b>/NNNNN.npz as the grasp policy loads them; scale is
  // the inverse of the object's. Then the same dicts as DexGraspNet records.
  RunPython(dir.path(), R"(
def qpos(i):
    d = {'robot0:FFJ3': 0.1 * i, 'robot0:THJ0': -0.2}
    d.update({'WRJRx': 0.3, 'WRJRy': -0.2, 'WRJRz': 1.1, 'WRJTx': 0.01 * i, 'WRJTy': -0.09, 'WRJTz': 0.05})
    return d
for i in range(2):
    os.makedirs('datasetv4.1/sem/Car-669043a8', exist_ok=True)
    np.savez('datasetv4.1/sem/Car-669043a8/%05d.npz' % i, qpos=qpos(i), scale=12.5,
             plane=np.array([0., 0., 1., 0.04]))
np.savez('no_scale.npz', qpos=qpos(0))
np.save('core-mug-1.npy', np.array([{'qpos': qpos(i), 'scale': 0.08} for i in range(3)], dtype=object))
np.save('bad_records.npy', np.array([{'qpos': qpos(0), 'scale': 0.08}, {'scale': 0.08}], dtype=object))
)");
  const GraspFormatResult result = Read("unidexgrasp", dir.path() / "datasetv4.1");
  ASSERT_EQ(result.grasps.size(), 2u);
  const ImportedGrasp& g = result.grasps[1];
  EXPECT_EQ(g.object, "sem-Car-669043a8");
  EXPECT_TRUE(g.hand.empty());
  ASSERT_TRUE(g.scale);
  EXPECT_DOUBLE_EQ(*g.scale, 0.08);
  EXPECT_EQ(g.seed_index, 1);
  // transforms3d's euler2mat(rx, ry, rz) ('sxyz'): R = Rz Ry Rx.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_LT((g.X_OR.linear() - R).norm(), 1e-12);
  EXPECT_LT((g.X_OR.translation() - Eigen::Vector3d(0.01, -0.09, 0.05)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(Joint(g, "robot0:FFJ3"), 0.1);
  EXPECT_THAT(InputErrorOf([&] { Read("unidexgrasp", dir.path() / "no_scale.npz"); }),
              HasSubstr("no_scale.npz"));

  GraspFormatOptions shadow;
  shadow.hand = "shadow";
  const GraspFormatResult records = Read("dexgraspnet", dir.path() / "core-mug-1.npy", shadow);
  ASSERT_EQ(records.grasps.size(), 3u);
  EXPECT_EQ(records.grasps[2].object, "core-mug-1");
  EXPECT_EQ(records.grasps[2].hand, "shadow");
  EXPECT_LT((records.grasps[2].X_OR.linear() - R).norm(), 1e-12);
  EXPECT_THAT(InputErrorOf([&] { Read("dexgraspnet", dir.path() / "bad_records.npy"); }),
              HasSubstr("bad_records.npy: record 1: missing key 'qpos'"));
}

TEST(GraspFormats, TaskGraspPredictorsGiveCandidateIds) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("formats-taskgrasp");
  // GraspMolmo's eval_tg.py results and GCNGrasp's results2_ap pickle (its
  // probabilities as the NumPy float32 scalars a torch loop appends).
  RunPython(dir.path(), R"(
res = {'0': {'results': {
    '124_paint_roller-0-paint': {'pred_grasp_id': 7, 'gt_grasp_ids': [3, 7], 'success': True},
    '124_paint_roller-1-paint': {'pred_grasp_id': 3, 'gt_grasp_ids': [3, 7], 'success': True},
    '003_pan-0-pour': {'pred_grasp_id': None, 'gt_grasp_ids': [1], 'success': False}},
    'ckpt_dir': 'x', 'split': 't', 'n_samples': 3, 'n_succ': 2, 'fold': 0}}
json.dump(res, open('results_molmo_t.json', 'w'))
probs = {'003_pan': {'pour': [np.float32(0.2), np.float32(0.9), np.float32(0.4)]}}
pickle.dump({'preds': {}, 'probs': probs, 'labels': {}, 'random': np.zeros(3)},
            open('results.pkl', 'wb'))
)");
  const GraspFormatResult molmo = Read("graspmolmo", dir.path() / "results_molmo_t.json");
  ASSERT_EQ(molmo.grasps.size(), 2u);
  EXPECT_EQ(molmo.grasps[0].object, "124_paint_roller");
  EXPECT_EQ(molmo.grasps[0].task, "paint");
  EXPECT_EQ(molmo.grasps[0].grasp_id, 7);
  EXPECT_EQ(molmo.grasps[1].seed_index, 1);  // the second view
  ASSERT_EQ(molmo.skipped.size(), 1u);
  EXPECT_THAT(molmo.skipped[0], HasSubstr("003_pan-0-pour"));
  GraspFormatOptions fold;
  fold.fold = "1";
  EXPECT_THAT(InputErrorOf([&] { Read("graspmolmo", dir.path() / "results_molmo_t.json", fold); }),
              HasSubstr("has no fold '1' (it has 0)"));

  gd::testing::WriteFile(dir.path() / "test_split.txt",
                         "003_pan-4-pour:1\n003_pan-9-pour:-1\n003_pan-12-pour:1\n");
  GraspFormatOptions split;
  split.split = dir.path() / "test_split.txt";
  const GraspFormatResult gcn = Read("gcngrasp", dir.path() / "results.pkl", split);
  ASSERT_EQ(gcn.grasps.size(), 3u);
  EXPECT_EQ(gcn.grasps[1].grasp_id, 9);
  EXPECT_NEAR(*gcn.grasps[1].score, 0.9, 1e-6);
  EXPECT_THAT(InputErrorOf([&] { Read("gcngrasp", dir.path() / "results.pkl"); }),
              HasSubstr("split file"));
  gd::testing::WriteFile(dir.path() / "test_split.txt", "003_pan-4-pour:1\n003_pan-9-pour:-1\n");
  EXPECT_THAT(
      InputErrorOf([&] { Read("gcngrasp", dir.path() / "results.pkl", split); }),
      HasSubstr("results.pkl: probs['003_pan']['pour']: 3 probabilities, but the split file"));
  EXPECT_THAT(InputErrorOf([&] { FindGraspFormat("lan-grasp"); }),
              HasSubstr("expected one of dexgys, dexdiffuser"));
}

}  // namespace
