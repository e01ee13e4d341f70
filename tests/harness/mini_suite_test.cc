#include "benchmarks/mini/mini_suite.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/support/test_support.h"

namespace gd::benchmarks {
namespace {

using assets::TriangleMesh;
using Eigen::Vector3d;

// The largest distance (m) of any vertex in front of any face's plane: <= 0 up
// to rounding for a convex piece wound outward.
double MaxPlaneExcess(const TriangleMesh& mesh, const Vector3d& point) {
  double excess = -1e300;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vector3d a = mesh.vertices.col(mesh.faces(0, f));
    const Vector3d normal = (mesh.vertices.col(mesh.faces(1, f)) - a)
                                .cross(mesh.vertices.col(mesh.faces(2, f)) - a)
                                .normalized();
    excess = std::max(excess, normal.dot(point - a));
  }
  return excess;
}

double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    volume +=
        mesh.vertices.col(mesh.faces(0, f))
            .dot(mesh.vertices.col(mesh.faces(1, f)).cross(mesh.vertices.col(mesh.faces(2, f))));
  }
  return volume / 6;
}

// Closed and consistently wound: every directed edge occurs once and its
// reverse once, so each edge is shared by exactly two faces.
bool IsClosedManifold(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) ++directed[{mesh.faces(k, f), mesh.faces((k + 1) % 3, f)}];
  }
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) return false;
  }
  return true;
}

Eigen::AlignedBox3d Bounds(const MiniObject& object, const std::string& part = "") {
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < object.pieces.size(); ++i) {
    if (part.empty() || object.piece_labels[i] == part) box.extend(object.pieces[i].Bounds());
  }
  return box;
}

const MiniObject& Find(const std::vector<MiniObject>& objects, const std::string& code) {
  const auto it = std::find_if(objects.begin(), objects.end(),
                               [&](const MiniObject& o) { return o.code == code; });
  if (it == objects.end()) throw std::runtime_error("no object " + code);
  return *it;
}

TEST(MiniSuiteTest, EveryObjectHasItsPartsLabelsAndTasks) {
  const std::vector<MiniObject> objects = BuildMiniObjects();
  std::vector<std::string> codes;
  for (const MiniObject& object : objects) codes.push_back(object.code);
  EXPECT_EQ(codes,
            (std::vector<std::string>{"mini-mug", "mini-knife", "mini-hammer", "mini-spatula",
                                      "mini-screwdriver", "mini-bottle", "mini-pan"}));
  for (const MiniObject& object : objects) {
    SCOPED_TRACE(object.code);
    EXPECT_EQ(object.code, "mini-" + object.category);
    EXPECT_EQ(object.parts.size(), 2u);
    EXPECT_GT(object.mass_kg, 0.05);
    EXPECT_LT(object.mass_kg, 1.5);
    ASSERT_EQ(object.piece_labels.size(), object.pieces.size());
    for (size_t i = 0; i < object.pieces.size(); ++i) {
      EXPECT_EQ(object.pieces[i].name, "convex_" + std::to_string(i));
      EXPECT_NE(std::find(object.parts.begin(), object.parts.end(), object.piece_labels[i]),
                object.parts.end())
          << object.piece_labels[i];
    }
    for (const std::string& part : object.parts) {
      EXPECT_NE(std::find(object.piece_labels.begin(), object.piece_labels.end(), part),
                object.piece_labels.end())
          << "no piece for part " << part;
    }
    ASSERT_FALSE(object.tasks.empty());
    for (const MiniTask& task : object.tasks) {
      EXPECT_FALSE(task.instruction.empty());
      EXPECT_NE(std::find(object.parts.begin(), object.parts.end(), task.part), object.parts.end())
          << task.task << " -> " << task.part;
    }
  }
  EXPECT_EQ(Find(objects, "mini-mug").tasks[0].part, "handle");
  EXPECT_EQ(Find(objects, "mini-knife").tasks[1].part, "blade");
  EXPECT_EQ(Find(objects, "mini-bottle").tasks[0].part, "cap");
}

TEST(MiniSuiteTest, EveryPieceIsAClosedOutwardConvexPolyhedron) {
  for (const MiniObject& object : BuildMiniObjects()) {
    for (const TriangleMesh& piece : object.pieces) {
      SCOPED_TRACE(object.code + " " + piece.name);
      ASSERT_GE(piece.num_vertices(), 4);
      EXPECT_TRUE(IsClosedManifold(piece));
      EXPECT_GT(SignedVolume(piece), 1e-9);  // > 1 mm^3, and positive: wound outward
      for (int f = 0; f < piece.num_faces(); ++f) {
        const Vector3d a = piece.vertices.col(piece.faces(0, f));
        EXPECT_GT((piece.vertices.col(piece.faces(1, f)) - a)
                      .cross(piece.vertices.col(piece.faces(2, f)) - a)
                      .norm(),
                  1e-10)
            << "degenerate face " << f;
      }
      for (int i = 0; i < piece.num_vertices(); ++i) {
        EXPECT_LE(MaxPlaneExcess(piece, piece.vertices.col(i)), 1e-9) << "vertex " << i;
      }
    }
  }
}

TEST(MiniSuiteTest, ObjectsHaveRealSizesAboutTheBoxCentreAndRestOnATable) {
  // Extents (m) along x, y, z: [low, high] of the real objects' range. Long
  // tools lie along x with the thin axis along z.
  const std::map<std::string, std::array<std::array<double, 2>, 3>> ranges = {
      {"mini-mug", {{{0.10, 0.12}, {0.075, 0.085}, {0.09, 0.10}}}},
      {"mini-knife", {{{0.20, 0.25}, {0.02, 0.04}, {0.01, 0.025}}}},
      {"mini-hammer", {{{0.28, 0.34}, {0.09, 0.13}, {0.02, 0.035}}}},
      {"mini-spatula", {{{0.27, 0.33}, {0.06, 0.10}, {0.008, 0.02}}}},
      {"mini-screwdriver", {{{0.18, 0.22}, {0.02, 0.035}, {0.02, 0.035}}}},
      {"mini-bottle", {{{0.065, 0.075}, {0.065, 0.075}, {0.20, 0.25}}}},
      {"mini-pan", {{{0.38, 0.45}, {0.22, 0.26}, {0.035, 0.06}}}},
  };
  const std::vector<MiniObject> objects = BuildMiniObjects();
  ASSERT_EQ(objects.size(), ranges.size());
  for (const MiniObject& object : objects) {
    SCOPED_TRACE(object.code);
    const Eigen::AlignedBox3d box = Bounds(object);
    EXPECT_LT(box.center().norm(), 1e-12);
    const Vector3d size = box.sizes();
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_GE(size[axis], ranges.at(object.code)[axis][0]) << "axis " << axis;
      EXPECT_LE(size[axis], ranges.at(object.code)[axis][1]) << "axis " << axis;
    }
  }
  const Vector3d mug_body = Bounds(Find(objects, "mini-mug"), "body").sizes();
  EXPECT_NEAR(mug_body.x(), 0.08, 1e-12);
  EXPECT_NEAR(mug_body.z(), 0.095, 1e-12);
  const Eigen::AlignedBox3d pan_body = Bounds(Find(objects, "mini-pan"), "body");
  const Eigen::AlignedBox3d pan_handle = Bounds(Find(objects, "mini-pan"), "handle");
  EXPECT_NEAR(pan_body.sizes().x(), 0.24, 1e-12);
  EXPECT_NEAR(pan_handle.max().x() - pan_body.max().x(), 0.18, 1e-12);
}

TEST(MiniSuiteTest, MugAndPanBodiesAreHollow) {
  const std::vector<MiniObject> objects = BuildMiniObjects();
  for (const char* code : {"mini-mug", "mini-pan"}) {
    SCOPED_TRACE(code);
    const MiniObject& object = Find(objects, code);
    const Eigen::AlignedBox3d body = Bounds(object, "body");
    // The middle of the body and a point 1 cm above its floor lie 3 mm clear of
    // every piece: a hand can reach in (MuJoCo collides with each piece's hull).
    const Vector3d centre = body.center();
    for (const Vector3d& point :
         {centre, Vector3d(centre.x(), centre.y(), body.min().z() + 0.01)}) {
      for (const TriangleMesh& piece : object.pieces) {
        EXPECT_GT(MaxPlaneExcess(piece, point), 0.003)
            << piece.name << " holds " << point.transpose();
      }
    }
  }
}

std::map<std::string, std::string> ReadTree(const std::filesystem::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) {
      files[entry.path().lexically_relative(root).generic_string()] =
          testing::ReadFile(entry.path());
    }
  }
  return files;
}

TEST(MiniSuiteTest, WritesTheDexGraspNetLayoutIdenticallyEveryTime) {
  testing::ScratchDir a("mini-suite-a"), b("mini-suite-b");
  WriteMiniSuite(a.path());
  const std::map<std::string, std::string> first = ReadTree(a.path());
  WriteMiniSuite(a.path());
  WriteMiniSuite(b.path());
  EXPECT_EQ(ReadTree(a.path()), first);
  EXPECT_EQ(ReadTree(b.path()), first);

  const std::vector<MiniObject> objects = BuildMiniObjects();
  EXPECT_EQ(first.size(), 1 + 2 * objects.size());
  const nlohmann::json suite = nlohmann::json::parse(first.at("mini_suite.json"));
  EXPECT_EQ(suite.at("schema"), 1);
  ASSERT_EQ(suite.at("objects").size(), objects.size());
  for (size_t o = 0; o < objects.size(); ++o) {
    const MiniObject& object = objects[o];
    SCOPED_TRACE(object.code);
    const nlohmann::json& entry = suite["objects"][o];
    EXPECT_EQ(entry.at("code"), object.code);
    EXPECT_EQ(entry.at("parts"), object.parts);
    EXPECT_EQ(entry.at("mass_kg"), object.mass_kg);
    ASSERT_EQ(entry.at("tasks").size(), object.tasks.size());
    EXPECT_EQ(entry["tasks"][0].at("part"), object.tasks[0].part);

    const std::string folder = "meshdata/" + object.code + "/coacd/";
    const nlohmann::json parts = nlohmann::json::parse(first.at(folder + "parts.json"));
    EXPECT_EQ(parts.at("schema"), 1);
    EXPECT_EQ(parts.at("per"), "piece");
    EXPECT_EQ(parts.at("labels"), object.piece_labels);
    EXPECT_EQ(parts.at("parts"), object.parts);

    // What the mesh reader sees: one group per piece, in order.
    const std::vector<TriangleMesh> groups =
        assets::ReadMeshGroups(a.path() / folder / "decomposed.obj");
    ASSERT_EQ(groups.size(), object.pieces.size());
    for (size_t i = 0; i < groups.size(); ++i) {
      EXPECT_EQ(groups[i].name, object.pieces[i].name);
      EXPECT_EQ(groups[i].num_faces(), object.pieces[i].num_faces());
      const Eigen::AlignedBox3d read = groups[i].Bounds(), built = object.pieces[i].Bounds();
      EXPECT_LT((read.min() - built.min()).norm() + (read.max() - built.max()).norm(), 1e-6);
    }
  }
}

}  // namespace
}  // namespace gd::benchmarks
