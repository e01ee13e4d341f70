#include "assets/mesh.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>

#include "assets/error.h"
#include "assets/scene.h"
#include "tests/support/test_support.h"

namespace {

using gd::assets::ReadMesh;
using gd::assets::ReadMeshGroups;
using gd::assets::TriangleMesh;

constexpr char kTwoTetrahedra[] = R"(o convex_0
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
o convex_1
v 2 0 0
v 3 0 0
v 2 1 0
v 2 0 1
f 5 7 6
f 5 6 8
f 5 8 7
f 6 7 8
)";

TEST(MeshTest, ObjGroupsStayApart) {
  gd::testing::ScratchDir dir("mesh");
  gd::testing::WriteFile(dir.path() / "two.obj", kTwoTetrahedra);
  const std::vector<TriangleMesh> groups = ReadMeshGroups(dir.path() / "two.obj");
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].name, "convex_0");
  EXPECT_EQ(groups[1].name, "convex_1");
  for (const TriangleMesh& g : groups) {
    EXPECT_EQ(g.num_vertices(), 4);  // shared corners, not one per face corner
    EXPECT_EQ(g.num_faces(), 4);
  }
  EXPECT_DOUBLE_EQ(groups[1].Bounds().min().x(), 2.0);
  EXPECT_DOUBLE_EQ(groups[0].Bounds().max().x(), 1.0);
  const TriangleMesh merged = ReadMesh(dir.path() / "two.obj");
  EXPECT_EQ(merged.num_vertices(), 8);
  EXPECT_EQ(merged.num_faces(), 8);
}

TEST(MeshTest, WriteThenReadRoundTrips) {
  gd::testing::ScratchDir dir("mesh");
  gd::testing::WriteFile(dir.path() / "two.obj", kTwoTetrahedra);
  const std::vector<TriangleMesh> groups = ReadMeshGroups(dir.path() / "two.obj");
  gd::assets::WriteObjGroups(dir.path() / "copy.obj", groups);
  const std::vector<TriangleMesh> again = ReadMeshGroups(dir.path() / "copy.obj");
  ASSERT_EQ(again.size(), groups.size());
  for (size_t i = 0; i < groups.size(); ++i) {
    EXPECT_EQ(again[i].name, groups[i].name);
    EXPECT_TRUE(again[i].vertices.isApprox(groups[i].vertices));
    EXPECT_EQ(again[i].faces, groups[i].faces);
  }
}

TEST(MeshTest, ReadsAsciiStlAndPly) {
  gd::testing::ScratchDir dir("mesh");
  gd::testing::WriteFile(dir.path() / "tri.stl", R"(solid t
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.5 0 0
vertex 0 0.25 0
endloop
endfacet
endsolid t
)");
  const TriangleMesh stl = ReadMesh(dir.path() / "tri.stl");
  EXPECT_EQ(stl.num_faces(), 1);
  EXPECT_DOUBLE_EQ(stl.Bounds().max().x(), 0.5);
  EXPECT_DOUBLE_EQ(stl.Bounds().max().y(), 0.25);

  gd::testing::WriteFile(dir.path() / "quad.ply", R"(ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
2 0 0
2 3 0
0 3 0
4 0 1 2 3
)");
  const TriangleMesh ply = ReadMesh(dir.path() / "quad.ply");
  EXPECT_EQ(ply.num_faces(), 2);  // the quad is triangulated
  EXPECT_DOUBLE_EQ(ply.Bounds().max().y(), 3.0);
}

TEST(MeshTest, BadInputIsAnErrorNamingTheFile) {
  gd::testing::ScratchDir dir("mesh");
  gd::testing::WriteFile(dir.path() / "bad.obj", "o piece\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  try {
    ReadMeshGroups(dir.path() / "bad.obj");
    FAIL() << "expected an error";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.obj"), std::string::npos) << e.what();
  }
  gd::testing::WriteFile(dir.path() / "empty.obj", "# nothing\n");
  EXPECT_THROW(ReadMeshGroups(dir.path() / "empty.obj"), gd::InputError);
  gd::testing::WriteFile(dir.path() / "garbage.stl", std::string("\x01\x02garbage", 9));
  EXPECT_THROW(ReadMeshGroups(dir.path() / "garbage.stl"), gd::InputError);
  EXPECT_THROW(ReadMeshGroups(dir.path() / "missing.obj"), gd::InputError);
}

// A PLY header that declares more elements than its bytes can hold is
// refused before assimp allocates for them (a 75-byte file claiming 10⁸
// vertices made it spin for minutes); a real binary PLY still reads.
TEST(MeshTest, APlyHeaderClaimingMoreThanTheFileHoldsIsRefused) {
  gd::testing::ScratchDir dir("mesh");
  gd::testing::WriteFile(dir.path() / "huge.ply",
                         "ply\nformat ascii 1.0\nelement vertex 100000000\nproperty float x\n"
                         "end_header\n0\n");
  try {
    ReadMeshGroups(dir.path() / "huge.ply");
    FAIL() << "expected an error";
  } catch (const gd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.ply: the PLY header declares 100000000 elements "
                                         "'vertex', which need at least 200000000 bytes"),
              std::string::npos)
        << e.what();
  }
  // Binary: 3 floats a vertex, so 3 vertices need 36 bytes, and 35 is short by one.
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const int32_t indices[3] = {0, 1, 2};
  std::string body(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  body += '\3';
  body.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  gd::testing::WriteFile(dir.path() / "tri.ply", header + body);
  EXPECT_EQ(ReadMesh(dir.path() / "tri.ply").num_faces(), 1);
  gd::testing::WriteFile(dir.path() / "short.ply", header + body.substr(0, 35));
  EXPECT_THROW(ReadMeshGroups(dir.path() / "short.ply"), gd::InputError);
}

// Reading in a child process (the default, for the time limit) gives the
// groups reading in this process gives, bit for bit, on a real CoACD file.
TEST(MeshTest, ReadingInAChildGivesWhatReadingHereGives) {
  GD_REQUIRE_SHARED_DATA();
  const auto path = gd::testing::SharedDataDir() /
                    "dexgraspnet_sample/meshdata/core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03/coacd/"
                    "decomposed.obj";
  const std::vector<TriangleMesh> child = ReadMeshGroups(path);
  const std::vector<TriangleMesh> here = ReadMeshGroups(path, {.time_limit_s = 0});
  ASSERT_GT(here.size(), 1u);
  ASSERT_EQ(child.size(), here.size());
  for (size_t i = 0; i < here.size(); ++i) {
    EXPECT_EQ(child[i].name, here[i].name);
    EXPECT_EQ(child[i].vertices, here[i].vertices);
    EXPECT_EQ(child[i].faces, here[i].faces);
  }
  // The reader's own errors come back as they are.
  gd::testing::ScratchDir dir("mesh_child");
  gd::testing::WriteFile(dir.path() / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  const std::string here_error = gd::testing::InputErrorOf(
      [&] { ReadMeshGroups(dir.path() / "bad.obj", {.time_limit_s = 0}); });
  EXPECT_FALSE(here_error.empty());
  EXPECT_EQ(gd::testing::InputErrorOf([&] { ReadMeshGroups(dir.path() / "bad.obj"); }), here_error);
}

// A reader that does not finish in time is killed and the file refused.
TEST(MeshTest, AMeshThatTakesLongerThanTheLimitIsRefused) {
  gd::testing::ScratchDir dir("mesh_limit");
  std::string obj;
  for (int i = 0; i < 200000; ++i) obj += fmt::format("v {} {} {}\n", i, i % 7, i % 13);
  for (int i = 1; i + 2 <= 200000; i += 3) obj += fmt::format("f {} {} {}\n", i, i + 1, i + 2);
  gd::testing::WriteFile(dir.path() / "big.obj", obj);
  const std::string error = gd::testing::InputErrorOf(
      [&] { ReadMeshGroups(dir.path() / "big.obj", {.time_limit_s = 0.001}); });
  EXPECT_NE(error.find("big.obj: reading the mesh took longer than 0.001 s; refused"),
            std::string::npos)
      << error;
  EXPECT_EQ(ReadMeshGroups(dir.path() / "big.obj").front().num_vertices(), 199998);
}

TEST(MeshTest, EncodeMshLayout) {
  TriangleMesh mesh;
  mesh.vertices.resize(3, 3);
  mesh.vertices << 0, 1, 0, 0, 0, 1, 0, 0, 0;
  mesh.faces.resize(3, 1);
  mesh.faces << 0, 1, 2;
  const std::string bytes = gd::assets::EncodeMsh(mesh);
  ASSERT_EQ(bytes.size(), 16u + 9 * 4 + 3 * 4);
  int32_t header[4];
  std::memcpy(header, bytes.data(), 16);
  EXPECT_EQ(header[0], 3);
  EXPECT_EQ(header[3], 1);
}

}  // namespace

namespace {

// A capsule's vertices lie on its surface, its faces are wound outward (the
// signed volume is positive) and the volume approaches πr²L + 4/3πr³ as the
// tessellation refines (inscribed, so from below).
TEST(CapsuleMeshTest, ClosedOutwardAndOnTheSurface) {
  const Eigen::Vector3d a(0.1, -0.2, 0.3), b(0.1, 0.05, 0.35);
  const double r = 0.01, length = (b - a).norm();
  const double exact = M_PI * r * r * length + 4.0 / 3 * M_PI * r * r * r;
  double previous = 0;
  for (int segments : {8, 16, 64}) {
    const gd::assets::TriangleMesh mesh = gd::assets::CapsuleMesh(a, b, r, segments);
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      const Eigen::Vector3d p = mesh.vertices.col(v);
      const double t = std::clamp((p - a).dot(b - a) / (length * length), 0.0, 1.0);
      EXPECT_NEAR((p - (a + t * (b - a))).norm(), r, 1e-12);
    }
    const double volume = gd::assets::MeshVolume(mesh);
    EXPECT_GT(volume, previous);
    EXPECT_LT(volume, exact);
    previous = volume;
  }
  EXPECT_GT(previous, 0.99 * exact);
  EXPECT_THROW(gd::assets::CapsuleMesh(a, b, 0, 16), gd::InputError);
}

}  // namespace
