#include "assets/dexgraspbench.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::assets::DexGraspBenchGrasp;
using gd::testing::InputErrorOf;
using gd::testing::ScratchDir;

using gd::testing::kPython;

// JSON for the writer's spec; Python's json reads NaN.
std::string Num(double v) { return std::isnan(v) ? "NaN" : fmt::format("{:.17g}", v); }

std::string Arr(const std::vector<double>& values) {
  std::vector<std::string> parts;
  for (double v : values) parts.push_back(Num(v));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

std::string Quoted(const std::string& s) { return fmt::format("\"{}\"", s); }

// One grasp file for the writer: keys and their JSON values, in dict order.
struct GraspSpec {
  std::string obj_id = "core_bottle_523c";
  std::string subdir = "scale010_pose000";
  int index = 0;
  std::string dtype = "float64";
  std::vector<std::string> plain;  // keys written as plain Python values
  std::vector<std::pair<std::string, std::string>> data;

  void Set(const std::string& key, const std::string& json) {
    for (auto& [k, v] : data)
      if (k == key) {
        v = json;
        return;
      }
    data.emplace_back(key, json);
  }
  void Erase(const std::string& key) {
    std::erase_if(data, [&](const auto& kv) { return kv.first == key; });
  }
  std::string Json() const {
    std::vector<std::string> entries, plain_keys;
    for (const auto& [k, v] : data) entries.push_back(fmt::format("{}: {}", Quoted(k), v));
    for (const std::string& k : plain) plain_keys.push_back(Quoted(k));
    return fmt::format(
        R"({{"obj_id": "{}", "subdir": "{}", "index": {}, "dtype": "{}", "plain": [{}], )"
        R"("data": {{{}}}}})",
        obj_id, subdir, index, dtype, fmt::join(plain_keys, ", "), fmt::join(entries, ", "));
  }
  fs::path Path(const fs::path& out) const {
    return out / "graspdata" / obj_id / subdir / fmt::format("{}.npy", index);
  }
};

// [x y z qw qx qy qz] for a turn of `angle` about `axis`.
std::vector<double> Qpos7(const Eigen::Vector3d& p, double angle, const Eigen::Vector3d& axis) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis.normalized()));
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

std::vector<double> WithJoints(std::vector<double> root, int n, double base) {
  for (int i = 0; i < n; ++i) root.push_back(base + 0.0123 * i);
  return root;
}

// A ShadowHand grasp as convert_format.py writes it: 7 + 22 numbers per qpos.
GraspSpec ShadowGrasp() {
  GraspSpec g;
  g.Set("obj_pose", Arr(Qpos7({0.05, -0.1, 0.2}, M_PI / 6, Eigen::Vector3d::UnitX())));
  g.Set("obj_scale", Num(0.1));
  g.Set("obj_path", Quoted("assets/DGNObj/core_bottle_523c"));
  g.Set("pregrasp_qpos", Arr(WithJoints({0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 3.0}, 22, 0.0)));
  g.Set("grasp_qpos", Arr(WithJoints(Qpos7({0.01, -0.02, 0.25}, 0.7, {1, 2, 3}), 22, 0.1)));
  g.Set("squeeze_qpos", Arr(WithJoints(Qpos7({0.01, -0.02, 0.24}, 0.7, {1, 2, 3}), 22, 0.2)));
  return g;
}

// Runs the writer on `grasps` and `objects_json` into `out`.
void RunWriter(const fs::path& out, const std::vector<GraspSpec>& grasps,
               const std::string& objects_json = "[]") {
  std::vector<std::string> items;
  for (const GraspSpec& g : grasps) items.push_back(g.Json());
  const fs::path spec = out.parent_path() / (out.filename().string() + "_spec.json");
  const fs::path log = out.parent_path() / (out.filename().string() + "_stderr.txt");
  gd::testing::WriteFile(spec, fmt::format(R"({{"grasps": [{}], "objects": {}}})",
                                           fmt::join(items, ", "), objects_json));
  const std::string command =
      fmt::format("{} '{}/tests/assets/dexgraspbench_writer.py' '{}' '{}' 2> '{}'", kPython,
                  GD_SOURCE_DIR, spec.string(), out.string(), log.string());
  ASSERT_EQ(std::system(command.c_str()), 0) << gd::testing::ReadFile(log);
}

void ExpectPose(const Eigen::Isometry3d& X, const std::vector<double>& qpos) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]).normalized();
  EXPECT_LT((X.translation() - Eigen::Vector3d(qpos[0], qpos[1], qpos[2])).norm(), 1e-12);
  EXPECT_LT((X.linear() - q.toRotationMatrix()).norm(), 1e-12);
}

// The unit cube [0, 1]³, times `side`, faces wound outward; vertex x + 2y + 4z.
gd::assets::TriangleMesh Cube(double side) {
  gd::assets::TriangleMesh cube;
  cube.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i) cube.vertices.col(i) << (i & 1), (i >> 1 & 1), (i >> 2 & 1);
  cube.vertices *= side;
  cube.faces.resize(3, 12);
  cube.faces << 0, 0, 4, 4, 0, 0, 2, 2, 0, 0, 1, 1,  //
      2, 3, 5, 7, 1, 5, 6, 7, 4, 6, 3, 7,            //
      3, 1, 7, 6, 5, 4, 7, 3, 6, 2, 7, 5;
  return cube;
}

std::string PieceJson(const gd::assets::TriangleMesh& mesh) {
  std::vector<std::string> v, f;
  for (int i = 0; i < mesh.num_vertices(); ++i)
    v.push_back(Arr({mesh.vertices(0, i), mesh.vertices(1, i), mesh.vertices(2, i)}));
  for (int i = 0; i < mesh.num_faces(); ++i)
    f.push_back(fmt::format("[{}, {}, {}]", mesh.faces(0, i), mesh.faces(1, i), mesh.faces(2, i)));
  return fmt::format(R"({{"v": [{}], "f": [{}]}})", fmt::join(v, ", "), fmt::join(f, ", "));
}

TEST(DexGraspBenchTest, ReadsAGraspWrittenByNumpy) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("dgb_grasp");
  GraspSpec spec = ShadowGrasp();
  // e051dd6 also writes init_qpos (the pregrasp, for mocap hands).
  spec.Set("init_qpos", Arr(WithJoints({0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 3.0}, 22, 0.0)));
  ASSERT_NO_FATAL_FAILURE(RunWriter(dir.path() / "out", {spec}));

  const fs::path file = spec.Path(dir.path() / "out");
  const DexGraspBenchGrasp g = gd::assets::ReadDexGraspBenchGrasp(file);
  EXPECT_EQ(g.source, file);
  ExpectPose(g.X_WO, Qpos7({0.05, -0.1, 0.2}, M_PI / 6, Eigen::Vector3d::UnitX()));
  EXPECT_EQ(g.obj_scale, 0.1);
  EXPECT_EQ(g.obj_path, "assets/DGNObj/core_bottle_523c");
  // (0, 0, 0, 3) normalises to a half turn about z.
  EXPECT_LT(
      (g.pregrasp.X_WR.linear() - Eigen::Vector3d(-1, -1, 1).asDiagonal().toDenseMatrix()).norm(),
      1e-12);
  EXPECT_EQ(g.pregrasp.X_WR.translation(), Eigen::Vector3d(0, 0, 0.3));
  ExpectPose(g.grasp.X_WR, Qpos7({0.01, -0.02, 0.25}, 0.7, {1, 2, 3}));
  ExpectPose(g.squeeze.X_WR, Qpos7({0.01, -0.02, 0.24}, 0.7, {1, 2, 3}));
  EXPECT_EQ(g.pregrasp.joints, WithJoints({}, 22, 0.0));
  EXPECT_EQ(g.grasp.joints, WithJoints({}, 22, 0.1));
  EXPECT_EQ(g.squeeze.joints, WithJoints({}, 22, 0.2));
  EXPECT_EQ(g.extra_keys, std::vector<std::string>{"init_qpos"});
}

TEST(DexGraspBenchTest, AcceptsFloat32ArraysAndEveryScaleForm) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("dgb_forms");
  GraspSpec f32 = ShadowGrasp();  // BODex tensors are often float32
  f32.dtype = "float32";
  f32.index = 0;
  GraspSpec python_float = ShadowGrasp();
  python_float.index = 1;
  python_float.plain = {"obj_scale"};
  python_float.Set("obj_scale", Num(0.08));
  GraspSpec one_element = ShadowGrasp();
  one_element.index = 2;
  one_element.Set("obj_scale", Arr({0.12}));
  ASSERT_NO_FATAL_FAILURE(RunWriter(dir.path() / "out", {f32, python_float, one_element}));

  const DexGraspBenchGrasp a = gd::assets::ReadDexGraspBenchGrasp(f32.Path(dir.path() / "out"));
  EXPECT_EQ(a.obj_scale, static_cast<double>(0.1f));
  std::vector<double> widened;
  for (double v : WithJoints({}, 22, 0.1)) widened.push_back(static_cast<float>(v));
  EXPECT_EQ(a.grasp.joints, widened);
  EXPECT_EQ(a.X_WO.translation().y(), static_cast<double>(-0.1f));
  EXPECT_EQ(gd::assets::ReadDexGraspBenchGrasp(python_float.Path(dir.path() / "out")).obj_scale,
            0.08);
  EXPECT_EQ(gd::assets::ReadDexGraspBenchGrasp(one_element.Path(dir.path() / "out")).obj_scale,
            0.12);
}

TEST(DexGraspBenchTest, RejectsBadFilesNamingFileAndKey) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("dgb_bad");
  std::vector<GraspSpec> specs;
  std::vector<std::vector<std::string>> expected;  // substrings of each message
  auto add = [&](GraspSpec g, std::vector<std::string> parts) {
    g.index = static_cast<int>(specs.size());
    specs.push_back(std::move(g));
    expected.push_back(std::move(parts));
  };
  GraspSpec g = ShadowGrasp();
  g.Set("grasp_qpos", Arr({0, 0, 0, 1, 0}));
  add(g, {"key 'grasp_qpos'", "≥ 7 numbers", "found 5"});
  g = ShadowGrasp();
  g.Erase("grasp_qpos");
  add(g, {"missing key 'grasp_qpos'"});
  g = ShadowGrasp();
  std::vector<double> squeeze = WithJoints(Qpos7({0, 0, 0}, 0, {0, 0, 1}), 22, 0.2);
  squeeze[10] = std::nan("");
  g.Set("squeeze_qpos", Arr(squeeze));
  add(g, {"key 'squeeze_qpos'", "element 10 is nan"});
  g = ShadowGrasp();
  g.Set("obj_pose", Arr({0.1, 0, 0, 0, 0, 0, 0}));
  add(g, {"key 'obj_pose'", "non-zero"});
  g = ShadowGrasp();
  g.Set("obj_pose", Arr({0.1, 0, 0, 1, 0, 0}));
  add(g, {"key 'obj_pose'", "expected 7 numbers", "found 6"});
  g = ShadowGrasp();
  g.Set("obj_scale", Quoted("0.1"));
  add(g, {"key 'obj_scale'", "expected a number, found str"});
  g = ShadowGrasp();
  g.Set("obj_scale", Num(0));
  add(g, {"key 'obj_scale'", "> 0, found 0"});
  g = ShadowGrasp();
  g.plain = {"obj_path"};
  g.Set("obj_path", "3");
  add(g, {"key 'obj_path'", "expected a str, found int"});
  ASSERT_NO_FATAL_FAILURE(RunWriter(dir.path() / "out", specs));

  for (size_t i = 0; i < specs.size(); ++i) {
    const fs::path file = specs[i].Path(dir.path() / "out");
    SCOPED_TRACE(file.string());
    const std::string message = InputErrorOf([&] { gd::assets::ReadDexGraspBenchGrasp(file); });
    EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << message;
    for (const std::string& part : expected[i]) {
      EXPECT_NE(message.find(part), std::string::npos) << message;
    }
  }
  // A numeric array is not a grasp dict.
  const fs::path plain = dir.path() / "plain.npy";
  gd::testing::WriteFile(plain, gd::testing::NpyF8("(7,)", {0, 0, 0, 1, 0, 0, 0}));
  const std::string message = InputErrorOf([&] { gd::assets::ReadDexGraspBenchGrasp(plain); });
  EXPECT_NE(message.find(plain.string() + ": expected np.save of a dict"), std::string::npos)
      << message;
}

TEST(DexGraspBenchTest, ExtraKeyAndPregraspOfAnotherLength) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("dgb_mismatch");
  GraspSpec mismatched = ShadowGrasp();
  mismatched.Set("approach_qpos", Arr({1, 2, 3}));
  mismatched.Set("pregrasp_qpos", Arr(WithJoints(Qpos7({0, 0, 0.3}, 0, {0, 0, 1}), 16, 0.0)));
  GraspSpec matched = mismatched;
  matched.index = 1;
  matched.Set("pregrasp_qpos", Arr(WithJoints(Qpos7({0, 0, 0.3}, 0, {0, 0, 1}), 22, 0.0)));
  ASSERT_NO_FATAL_FAILURE(RunWriter(dir.path() / "out", {mismatched, matched}));

  const fs::path file = mismatched.Path(dir.path() / "out");
  const std::string message = InputErrorOf([&] { gd::assets::ReadDexGraspBenchGrasp(file); });
  EXPECT_EQ(message, file.string() + ": key 'grasp_qpos': 29 numbers, but 'pregrasp_qpos' has 23");
  // The extra key alone is no error.
  const DexGraspBenchGrasp g = gd::assets::ReadDexGraspBenchGrasp(matched.Path(dir.path() / "out"));
  EXPECT_EQ(g.extra_keys, std::vector<std::string>{"approach_qpos"});
  EXPECT_EQ(g.pregrasp.joints.size(), 22u);
}

TEST(DexGraspBenchTest, ListsGraspsByObjectSubdirAndNumber) {
  ScratchDir dir("dgb_list");
  const fs::path root = dir.path() / "graspdata";
  for (const char* rel :
       {"core_mug_b/scale010_pose000/10.npy", "core_mug_b/scale010_pose000/2.npy",
        "core_mug_b/scale006_pose000/1.npy", "core_bottle_a/scale012_pose000/0.npy",
        "core_mug_b/scale010_pose000/0.npy", "core_mug_b/scale010_pose000/notes.txt",
        "core_mug_b/stray.npy"}) {
    gd::testing::WriteFile(root / rel, "");
  }
  const auto files = gd::assets::ListDexGraspBenchGrasps(root);
  std::vector<std::string> got;
  for (const auto& f : files) {
    got.push_back(fmt::format("{}/{}/{}", f.obj_id, f.subdir, f.index));
    EXPECT_EQ(f.path, root / f.obj_id / f.subdir / fmt::format("{}.npy", f.index));
  }
  EXPECT_EQ(got, (std::vector<std::string>{
                     "core_bottle_a/scale012_pose000/0", "core_mug_b/scale006_pose000/1",
                     "core_mug_b/scale010_pose000/0", "core_mug_b/scale010_pose000/2",
                     "core_mug_b/scale010_pose000/10"}));

  gd::testing::WriteFile(root / "core_mug_b/scale006_pose000/best.npy", "");
  std::string message = InputErrorOf([&] { gd::assets::ListDexGraspBenchGrasps(root); });
  EXPECT_NE(message.find("best.npy: expected a grasp file named <i>.npy"), std::string::npos)
      << message;
  message = InputErrorOf([&] { gd::assets::ListDexGraspBenchGrasps(dir.path() / "absent"); });
  EXPECT_NE(message.find((dir.path() / "absent").string() + ": not a folder"), std::string::npos)
      << message;
}

TEST(DexGraspBenchTest, ReadsAMeshProcessObjectFolder) {
  GD_REQUIRE_NUMPY();
  ScratchDir dir("dgb_object");
  gd::assets::TriangleMesh tetra;
  tetra.vertices.resize(3, 4);
  // 0.1 is not a float: assimp reads it as 0.1f.
  tetra.vertices << 0, 0.25, 0, 0,  //
      0, 0, 0.5, 0,                 //
      -0.1, -0.1, -0.1, 0.4;
  tetra.faces.resize(3, 4);
  tetra.faces << 0, 0, 0, 1,  //
      2, 1, 3, 2,             //
      1, 3, 2, 3;
  const std::string objects = fmt::format(
      R"([{{"folder": "assets/DGNObj/core_a", "pieces": [{}, {}],
           "info": {{"mass": 0.54695, "density": 1.0, "scale": 1.0,
                    "gravity_center": [0.001, -0.002, 0.03], "obb": [0.676, 0.677, 1.79]}}}}])",
      PieceJson(Cube(0.5)), PieceJson(tetra));
  ASSERT_NO_FATAL_FAILURE(RunWriter(dir.path() / "out", {}, objects));
  const fs::path folder = dir.path() / "out/assets/DGNObj/core_a";
  gd::testing::WriteFile(folder / "urdf/meshes/README.txt", "not a piece");

  const gd::assets::DexGraspBenchObject object = gd::assets::ReadMeshProcessObject(folder);
  EXPECT_EQ(object.folder, folder);
  ASSERT_EQ(object.pieces.size(), 2u);
  EXPECT_EQ(object.piece_files[1], folder / "urdf/meshes/convex_piece_001.obj");
  // assimp renumbers vertices (in order of first use) but keeps the faces.
  auto expect_same_corners = [](const gd::assets::TriangleMesh& got,
                                const gd::assets::TriangleMesh& want) {
    ASSERT_EQ(got.num_faces(), want.num_faces());
    EXPECT_EQ(got.num_vertices(), want.num_vertices());
    for (int f = 0; f < want.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f a = got.vertices.col(got.faces(k, f)).cast<float>();
        const Eigen::Vector3f b = want.vertices.col(want.faces(k, f)).cast<float>();
        EXPECT_TRUE(a == b) << "face " << f << " corner " << k << ": " << a.transpose() << " vs "
                            << b.transpose();
      }
    }
  };
  expect_same_corners(object.pieces[0], Cube(0.5));
  expect_same_corners(object.pieces[1], tetra);
  // Read as float32 and widened: exact for 0.25, not for 0.1.
  EXPECT_EQ(object.pieces[1].vertices.row(2).minCoeff(), static_cast<double>(-0.1f));
  EXPECT_EQ(object.info.mass, 0.54695);
  EXPECT_EQ(object.info.density, 1.0);
  EXPECT_EQ(object.info.scale, 1.0);
  EXPECT_EQ(object.info.gravity_center, Eigen::Vector3d(0.001, -0.002, 0.03));
  EXPECT_EQ(object.info.obb, Eigen::Vector3d(0.676, 0.677, 1.79));
  EXPECT_TRUE(object.ScaledPieces(0.1)[0].vertices == 0.1 * object.pieces[0].vertices);

  gd::testing::WriteFile(folder / "info/simplified.json",
                         R"({"mass": 1, "scale": 1, "gravity_center": [0, 0, 0], "obb": [1, 1]})");
  std::string message = InputErrorOf([&] { gd::assets::ReadMeshProcessObject(folder); });
  EXPECT_EQ(message, (folder / "info/simplified.json").string() + ": missing key 'density'");
  gd::testing::WriteFile(folder / "info/simplified.json",
                         R"({"mass": 1, "density": 1, "scale": 1, "gravity_center": [0, 0, 0],
                             "obb": [1, 1]})");
  message = InputErrorOf([&] { gd::assets::ReadMeshProcessObject(folder); });
  EXPECT_NE(message.find("simplified.json: key 'obb': expected 3 numbers, found [1,1]"),
            std::string::npos)
      << message;
  fs::remove(folder / "info/simplified.json");
  message = InputErrorOf([&] { gd::assets::ReadMeshProcessObject(folder); });
  EXPECT_NE(message.find("simplified.json"), std::string::npos) << message;
  message = InputErrorOf([&] { gd::assets::ReadMeshProcessObject(dir.path()); });
  EXPECT_NE(message.find("expected urdf/meshes/*.obj"), std::string::npos) << message;
}

TEST(DexGraspBenchTest, ResolvesObjPathUnderARoot) {
  ScratchDir dir("dgb_resolve");
  const fs::path repo = dir.path() / "repo", flat = dir.path() / "flat";
  fs::create_directories(repo / "assets/DGNObj/core_a");
  fs::create_directories(flat / "core_b");
  EXPECT_EQ(gd::assets::ResolveDexGraspBenchObject("assets/DGNObj/core_a", repo),
            repo / "assets/DGNObj/core_a");
  EXPECT_EQ(gd::assets::ResolveDexGraspBenchObject("assets/DGNObj/core_b/", flat), flat / "core_b");
  const std::string message =
      InputErrorOf([&] { gd::assets::ResolveDexGraspBenchObject("assets/object/x/core_c", flat); });
  EXPECT_EQ(message,
            fmt::format("object 'assets/object/x/core_c': no folder at {}, {}",
                        (flat / "assets/object/x/core_c").string(), (flat / "core_c").string()));
}

TEST(DexGraspBenchTest, MassOfAUnitCubePiece) {
  gd::assets::DexGraspBenchObject object;
  object.pieces = {Cube(1.0)};
  // simplified.json's mass/(density·scale³) = 0.5: the simplified mesh is half the piece.
  object.info.mass = 0.5;
  object.info.density = 1.0;
  object.info.scale = 1.0;
  // density = 0.1 / (0.5 · 0.1³) = 200 kg/m³; the piece at 0.1 holds 0.001 m³.
  EXPECT_NEAR(gd::assets::DexGraspBenchObjectDensity(object.info, 0.1), 200, 1e-9);
  EXPECT_NEAR(gd::assets::DexGraspBenchObjectMass(object, 0.1), 0.2, 1e-15);
  // obj_coef = 2 / (2 · 0.5³) = 8; density = 0.1 / (8 · 0.1³) = 12.5; mass = 12.5 · 0.001.
  object.info = {2.0, 2.0, 0.5};
  EXPECT_NEAR(gd::assets::DexGraspBenchObjectMass(object, 0.1), 0.0125, 1e-15);
  EXPECT_NEAR(gd::assets::DexGraspBenchObjectMass(object, 0.1, 0.03), 0.00375, 1e-15);
  // Pieces that are exactly the simplified mesh get the target mass; winding does not matter.
  object.info = {1.0, 1.0, 1.0};
  object.pieces[0].faces.row(1).swap(object.pieces[0].faces.row(2));
  EXPECT_NEAR(gd::assets::DexGraspBenchObjectMass(object, 0.06), 0.1, 1e-15);
  EXPECT_THROW(gd::assets::DexGraspBenchObjectMass(object, 0.0), gd::InputError);
}

}  // namespace
