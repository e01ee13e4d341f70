#include "assets/object_set.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "assets/error.h"
#include "assets/mujoco_util.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::assets::ObjectSet;
using gd::assets::RealObject;
using gd::assets::TriangleMesh;
using gd::testing::InputErrorOf;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;
using ::testing::HasSubstr;

// An ASCII PLY of `meshes`, each with its own vertices (as a CAD exporter
// writes bodies), under a header with `comment`.
std::string AsciiPly(const std::vector<TriangleMesh>& meshes, const std::string& comment) {
  int vertices = 0, faces = 0;
  for (const TriangleMesh& m : meshes) {
    vertices += m.num_vertices();
    faces += m.num_faces();
  }
  std::string out = "ply\nformat ascii 1.0\n" + comment +
                    fmt::format(
                        "element vertex {}\nproperty float x\nproperty float y\nproperty float "
                        "z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
                        vertices, faces);
  for (const TriangleMesh& m : meshes)
    for (int v = 0; v < m.num_vertices(); ++v)
      out += fmt::format("{} {} {}\n", m.vertices(0, v), m.vertices(1, v), m.vertices(2, v));
  int base = 0;
  for (const TriangleMesh& m : meshes) {
    for (int f = 0; f < m.num_faces(); ++f)
      out += fmt::format("3 {} {} {}\n", base + m.faces(0, f), base + m.faces(1, f),
                         base + m.faces(2, f));
    base += m.num_vertices();
  }
  return out;
}

// The prism of height `h` over the polygon `xy` (counter-clockwise), its
// caps fanned from xy[0], which must see every other corner.
TriangleMesh Prism(const std::vector<Eigen::Vector2d>& xy, double h) {
  const int n = static_cast<int>(xy.size());
  TriangleMesh mesh;
  mesh.vertices.resize(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    mesh.vertices.col(i) << xy[i].x(), xy[i].y(), 0;
    mesh.vertices.col(n + i) << xy[i].x(), xy[i].y(), h;
  }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    faces.emplace_back(i, j, n + j);
    faces.emplace_back(i, n + j, n + i);
  }
  for (int i = 1; i + 1 < n; ++i) {
    faces.emplace_back(0, i + 1, i);
    faces.emplace_back(n, n + i, n + i + 1);
  }
  mesh.faces.resize(3, faces.size());
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(f) = faces[f];
  return mesh;
}

TEST(PlyHeaderLengthUnit, ReadsTheUnitACommentStatesAndRefusesOneItDoesNotKnow) {
  ScratchDir dir("ply-unit");
  const TriangleMesh box = gd::testing::BoxMesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  WriteFile(dir.path() / "mm.ply",
            AsciiPly({box}, "comment SOLIDWORKS generated,length unit = millimeters\n"));
  WriteFile(dir.path() / "none.ply", AsciiPly({box}, ""));
  WriteFile(dir.path() / "odd.ply", AsciiPly({box}, "comment length unit = furlongs\n"));
  std::string stated;
  EXPECT_EQ(gd::assets::PlyHeaderLengthUnit(dir.path() / "mm.ply", &stated), 0.001);
  EXPECT_EQ(stated, "millimeters");
  EXPECT_EQ(gd::assets::PlyHeaderLengthUnit(dir.path() / "none.ply", &stated), std::nullopt);
  const std::string error =
      InputErrorOf([&] { gd::assets::PlyHeaderLengthUnit(dir.path() / "odd.ply", nullptr); });
  EXPECT_THAT(error, HasSubstr("odd.ply: line 3"));
  EXPECT_THAT(error, HasSubstr("furlongs"));
}

// Two CAD bodies that touch along a face share vertex positions but not
// vertex indices: joined by position, they would be one body.
TEST(ObjectSet, SplitsAMillimetrePlyIntoItsTouchingBodiesInMetres) {
  ScratchDir dir("object-set");
  const TriangleMesh lower = gd::testing::BoxMesh({0, 0, 0}, {20, 10, 10});
  const TriangleMesh upper = gd::testing::BoxMesh({0, 0, 10}, {20, 10, 40});
  WriteFile(dir.path() / "tool" / "mesh.ply",
            AsciiPly({lower, upper}, "comment length unit = millimeters\n"));
  WriteFile(dir.path() / "tool" / "parts.json",
            R"({"schema": 1, "per": "piece", "labels": ["head", "handle"]})");
  WriteFile(dir.path() / "tool" / "tasks.json",
            R"({"schema": 1, "category": "tool", "tasks": [{"task": "handover",
                "instruction": "Hand it over.", "part": "head"}]})");
  const ObjectSet set(dir.path());
  ASSERT_EQ(set.ObjectCodes(), std::vector<std::string>{"tool"});
  const RealObject object = set.LoadObject("tool");
  EXPECT_EQ(object.form, "mesh");
  EXPECT_EQ(object.meters_per_unit, 0.001);
  EXPECT_THAT(object.unit_source, HasSubstr("PLY header of mesh.ply"));
  ASSERT_EQ(object.pieces.size(), 2u);
  EXPECT_NEAR(object.pieces[1].Bounds().max().z(), 0.040, 1e-9);
  EXPECT_NEAR(std::abs(gd::assets::MeshVolume(object.pieces[0])), 2e-6, 1e-12);
  EXPECT_EQ(object.piece_labels, (std::vector<std::string>{"head", "handle"}));
  ASSERT_TRUE(object.tasks);
  EXPECT_EQ(object.tasks->tasks[0].part, "head");
  EXPECT_TRUE(object.warnings.empty()) << object.warnings[0];
  EXPECT_FALSE(object.mass);
}

// Per-face labels name the file's faces: where the file lists the upper
// body's faces first, the split (bodies by lowest vertex) still gives each
// body its own faces' label.
TEST(ObjectSet, PerFaceLabelsFollowTheFilesFacesAcrossTheSplit) {
  ScratchDir dir("object-set-faces");
  const TriangleMesh lower = gd::testing::BoxMesh({0, 0, 0}, {0.02, 0.01, 0.01});
  const TriangleMesh upper = gd::testing::BoxMesh({0, 0, 0.01}, {0.02, 0.01, 0.04});
  TriangleMesh file;
  file.vertices.resize(3, 16);
  file.vertices << lower.vertices, upper.vertices;
  file.faces.resize(3, 24);
  file.faces << (upper.faces.array() + 8).matrix(), lower.faces;
  WriteFile(dir.path() / "tool" / "mesh.ply", AsciiPly({file}, ""));
  std::vector<std::string> labels(12, "\"handle\"");
  labels.resize(24, "\"head\"");
  WriteFile(
      dir.path() / "tool" / "parts.json",
      fmt::format(R"({{"schema": 1, "per": "face", "labels": [{}]}})", fmt::join(labels, ", ")));
  const RealObject object = ObjectSet(dir.path()).LoadObject("tool");
  ASSERT_EQ(object.pieces.size(), 2u);
  EXPECT_NEAR(object.pieces[0].Bounds().max().z(), 0.01, 1e-9);  // the lower body
  EXPECT_EQ(object.piece_labels, (std::vector<std::string>{"head", "handle"}));
}

TEST(ObjectSet, MeasuresTheHullThatFillsAConcavityAndWarns) {
  ScratchDir dir("object-hull");
  // An L of area 3 m²·... in cm: its hull adds the triangle (2,1),(1,2),(1,1): area 0.5.
  const TriangleMesh l_shape = Prism({{1, 1}, {1, 2}, {0, 2}, {0, 0}, {2, 0}, {2, 1}}, 1);
  ASSERT_NEAR(gd::assets::MeshVolume(l_shape), 3, 1e-12);
  WriteFile(dir.path() / "l" / "l.ply", AsciiPly({l_shape}, ""));
  WriteFile(dir.path() / "l" / "object.yaml", "schema: 1\nlength_unit: cm\n");
  const RealObject object = ObjectSet(dir.path()).LoadObject("l");
  ASSERT_EQ(object.hulls.size(), 1u);
  EXPECT_NEAR(object.hulls[0].mesh_volume_m3, 3e-6, 1e-12);
  EXPECT_NEAR(object.hulls[0].hull_volume_m3, 3.5e-6, 1e-9);
  EXPECT_NEAR(object.hulls[0].Excess(), 1.0 / 6, 1e-3);
  EXPECT_THAT(object.unit_source, HasSubstr("length_unit: cm"));
  ASSERT_EQ(object.warnings.size(), 1u);
  EXPECT_THAT(object.warnings[0], HasSubstr("17% larger"));
}

TEST(ObjectSet, AnAmbiguousFolderIsListedAndItsLoadingSaysWhy) {
  ScratchDir dir("object-ambiguous");
  WriteFile(dir.path() / "a" / "one.xml", "<mujoco/>");
  WriteFile(dir.path() / "a" / "two.urdf", "<robot/>");
  WriteFile(dir.path() / "b" / "mesh.ply",
            AsciiPly({gd::testing::BoxMesh({0, 0, 0}, {1, 1, 1})}, ""));
  const ObjectSet set(dir.path());
  EXPECT_EQ(set.ObjectCodes(), (std::vector<std::string>{"a", "b"}));
  EXPECT_THAT(InputErrorOf([&] { set.LoadObject("a"); }),
              HasSubstr("2 model files (one.xml, two.urdf, ...): expected one MJCF or URDF"));
}

TEST(ObjectSet, AUnitTheMetadataAndTheHeaderDisagreeOnIsAnError) {
  ScratchDir dir("object-unit");
  WriteFile(dir.path() / "t" / "mesh.ply",
            AsciiPly({gd::testing::BoxMesh({0, 0, 0}, {1, 1, 1})}, "comment length unit = mm\n"));
  WriteFile(dir.path() / "t" / "object.yaml", "length_unit: m\n");
  const std::string error = InputErrorOf([&] { ObjectSet(dir.path()).LoadObject("t"); });
  EXPECT_THAT(error, HasSubstr("object.yaml (length_unit: m)"));
  EXPECT_THAT(error, HasSubstr("PLY header of mesh.ply"));
}

TEST(ObjectSet, AnUnphysicalInertiaFileIsRefusedNamingTheKey) {
  ScratchDir dir("object-inertia");
  WriteFile(dir.path() / "t" / "t.ply", AsciiPly({gd::testing::BoxMesh({0, 0, 0}, {1, 1, 1})}, ""));
  WriteFile(dir.path() / "t" / "Inertia.yaml",
            "OBJECT:\n  MASS: 0.5\n  COM_WRT_MESH: [0, 0, 0]\n  INERTIA_WRT_COM: [[1, 0, 0], [0, "
            "1, 0], [0, 0, 5]]\n");
  const std::string error = InputErrorOf([&] { ObjectSet(dir.path()).LoadObject("t"); });
  EXPECT_THAT(error, HasSubstr("Inertia.yaml: line 4: key 'OBJECT.INERTIA_WRT_COM'"));
  EXPECT_THAT(error, HasSubstr("principal moments [1 1 5]"));
  // A key spelt wrong is missing (the fuzzer found it escaping as a yaml-cpp error).
  WriteFile(dir.path() / "t" / "Inertia.yaml", "OBJECT:\n  MASS: 0.5\n  COM_WZT_MESH: [0, 0, 0]\n");
  EXPECT_THAT(InputErrorOf([&] { ObjectSet(dir.path()).LoadObject("t"); }),
              HasSubstr("key 'OBJECT.COM_WRT_MESH': missing: expected [x, y, z]"));
}

// The colliding geoms of an object MJCF, in its root body's frame, each a
// part named after its body; a visual geom and the floor are not pieces.
TEST(ObjectSet, ReadsAnObjectMjcfsCollisionGeomsAsPartsOfItsBodies) {
  ScratchDir dir("object-mjcf");
  WriteFile(dir.path() / "cup" / "cup.xml", R"(<mujoco>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body name="cup" pos="1 2 3">
      <freejoint/>
      <geom type="sphere" size="0.05" contype="0" conaffinity="0"/>
      <geom type="box" size="0.01 0.02 0.03" pos="0.1 0 0"/>
      <geom type="cylinder" size="0.04 0.005"/>
      <body name="handle" pos="0 0.2 0">
        <geom type="box" size="0.01 0.01 0.01"/>
      </body>
    </body>
  </worldbody>
</mujoco>)");
  const RealObject object = ObjectSet(dir.path()).LoadObject("cup");
  EXPECT_EQ(object.form, "mjcf");
  ASSERT_EQ(object.pieces.size(), 3u);
  EXPECT_EQ(object.piece_labels, (std::vector<std::string>{"cup", "cup", "handle"}));
  EXPECT_EQ(object.part_names, (std::vector<std::string>{"cup", "handle"}));
  EXPECT_TRUE(object.pieces[0].Bounds().isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0.09, -0.02, -0.03), Eigen::Vector3d(0.11, 0.02, 0.03)),
      1e-9));
  EXPECT_NEAR(object.pieces[2].Bounds().center().y(), 0.2, 1e-9);
  // The 32-gon prism inside the cylinder: 32/(2π) sin(2π/32) of its volume.
  EXPECT_NEAR(gd::assets::MeshVolume(object.pieces[1]),
              M_PI * 0.04 * 0.04 * 0.01 * (16 / M_PI) * std::sin(2 * M_PI / 32), 1e-12);
  for (const auto& hull : object.hulls) EXPECT_NEAR(hull.Excess(), 0, 1e-6);
}

TEST(SceneObject, TheObjectsOwnInertiaIsWhatMujocoSimulates) {
  gd::assets::SceneObject object;
  object.pieces = {gd::testing::BoxMesh({0, 0, 0}, {0.1, 0.02, 0.02})};
  gd::assets::MassProperties mass;
  mass.mass_kg = 0.3;
  mass.p_OC = Eigen::Vector3d(0.07, 0.01, 0.01);  // not the box's centroid
  mass.I_C = Eigen::Vector3d(2e-5, 3e-4, 3e-4).asDiagonal();
  object.inertia = mass;
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  const auto scene = gd::assets::CompileScene(hand, object, {});
  const mjModel* m = scene->model.get();
  const int body = scene->layout.object_body;
  EXPECT_NEAR(m->body_mass[body], 0.3, 1e-9);
  EXPECT_NEAR(m->body_ipos[3 * body], 0.07, 1e-9);
  std::vector<double> moments(m->body_inertia + 3 * body, m->body_inertia + 3 * body + 3);
  std::sort(moments.begin(), moments.end());
  EXPECT_NEAR(moments[0], 2e-5, 1e-10);
  EXPECT_NEAR(moments[2], 3e-4, 1e-10);
}

// ---- The shared real objects with the repository's annotations.

fs::path Annotations() { return fs::path(GD_SOURCE_DIR) / "benchmarks/annotations/real_objects"; }

TEST(RealObjects, EveryObjectIsFoundAndTheToolsSplitIntoTheirCadBodies) {
  GD_REQUIRE_SHARED_DATA();
  const ObjectSet set(gd::testing::SharedDataDir() / "real_objects", Annotations());
  const std::vector<std::string> codes = set.ObjectCodes();
  EXPECT_EQ(codes.size(), 16u);
  // Bodies per tool, as the dataset's README counts them.
  const std::map<std::string, size_t> bodies = {
      {"Hammer", 3},      {"Machinist Hammer", 2}, {"Rubber Mallet", 2},
      {"Screwdriver", 2}, {"Nut Screwdriver", 2},  {"Adjustable Wrench", 4},
      {"Box Wrench", 1},  {"Pliers", 3},           {"Hacksaw", 7},
      {"File", 3},        {"C Clamp", 5},          {"Allen Key", 1}};
  for (const auto& [tool, count] : bodies) {
    const RealObject object = set.LoadObject("workshop_tools/" + tool);
    EXPECT_EQ(object.pieces.size(), count) << tool;
    EXPECT_EQ(object.meters_per_unit, 0.001) << tool;
    ASSERT_TRUE(object.mass) << tool;
  }
  const RealObject hammer = set.LoadObject("workshop_tools/Hammer");
  EXPECT_NEAR(hammer.pieces[0]
                  .Bounds()
                  .merged(hammer.pieces[1].Bounds())
                  .merged(hammer.pieces[2].Bounds())
                  .sizes()
                  .y(),
              0.3115, 1e-4);
}

// The annotated parts carry the materials of Materials.txt: density times
// each body's volume must give the measured mass (wrong labels would not).
TEST(RealObjects, AnnotatedPartsTimesTheirMaterialsGiveTheMeasuredMass) {
  GD_REQUIRE_SHARED_DATA();
  const ObjectSet set(gd::testing::SharedDataDir() / "real_objects", Annotations());
  const std::map<std::string, std::map<std::string, double>> density = {
      {"Hammer", {{"handle", 1000}, {"head", 7800}, {"shaft", 2700}}},
      {"Screwdriver", {{"handle", 1300}, {"blade", 7800}}},
      {"File", {{"blade", 7800}, {"handle", 562}}},
      {"Rubber Mallet", {{"head", 1000}, {"handle", 562}}},
      {"C Clamp", {{"frame", 7800}, {"screw", 7800}, {"handle", 8500}}}};
  for (const auto& [tool, rho] : density) {
    const RealObject object = set.LoadObject("workshop_tools/" + tool);
    double mass = 0;
    for (size_t i = 0; i < object.pieces.size(); ++i)
      mass += rho.at(object.piece_labels.at(i)) * object.hulls[i].mesh_volume_m3;
    EXPECT_NEAR(mass / object.mass->mass_kg, 1, 0.005) << tool;
    // The annotations are inputs too (their hashes join the object's).
    std::set<std::string> names;
    for (const auto& file : object.files) names.insert(file.filename().string());
    EXPECT_TRUE(names.count("parts.json") && names.count("tasks.json") &&
                names.count("Inertia.yaml"))
        << tool;
  }
}

TEST(RealObjects, TheMugsHandlesAreLabelledAndOnlyTheOneMeshMugFillsItsHole) {
  GD_REQUIRE_SHARED_DATA();
  const fs::path root = gd::testing::SharedDataDir() / "real_objects";
  const ObjectSet set(root, Annotations());
  const RealObject ycb = set.LoadObject("ycb/025_mug/v0");
  std::vector<std::string> handle;
  for (size_t i = 0; i < ycb.pieces.size(); ++i)
    if (ycb.piece_labels[i] == "handle") handle.push_back(ycb.pieces[i].name);
  EXPECT_EQ(handle, (std::vector<std::string>{"025_mug_1", "025_mug_2", "025_mug_3", "025_mug_4"}));
  EXPECT_TRUE(ycb.warnings.empty());
  const RealObject mujoco = set.LoadObject("mujoco_mug");
  EXPECT_EQ(std::count(mujoco.piece_labels.begin(), mujoco.piece_labels.end(), "handle"), 13);
  EXPECT_TRUE(mujoco.warnings.empty());
  // The same mug's visual mesh, in centimetres, as one body: its hull fills the handle's hole.
  ScratchDir dir("one-mesh-mug");
  fs::create_directories(dir.path() / "mug");
  fs::create_symlink(root / "mujoco_mug" / "mug.obj", dir.path() / "mug" / "mug.obj");
  WriteFile(dir.path() / "mug" / "object.yaml", "length_unit: cm\n");
  const RealObject one = ObjectSet(dir.path()).LoadObject("mug");
  ASSERT_EQ(one.hulls.size(), 1u);
  EXPECT_GT(one.hulls[0].Excess(), 0.5);
  ASSERT_EQ(one.warnings.size(), 1u);
  EXPECT_THAT(one.warnings[0], HasSubstr("its convex hull, which MuJoCo collides"));
}

}  // namespace
