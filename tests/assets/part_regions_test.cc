#include "assets/part_regions.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "assets/dexgraspnet.h"
#include "assets/error.h"
#include "assets/part_labels.h"
#include "assets/taskgrasp.h"
#include "tests/support/meshes.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::InputError;
using gd::assets::PartRegions;
using gd::assets::TaskGraspDataset;
using gd::assets::TriangleMesh;
using gd::testing::BoxMesh;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;

// Never empty, so a missing throw reads plainly in a failed find().
std::string ErrorOf(const std::function<void()>& f) {
  const std::string error = gd::testing::InputErrorOf(f);
  return error.empty() ? "(no InputError)" : error;
}

// A 10 cm bar along x in two 5 cm pieces; the rules below split it into a
// body, a handle (x >= 5.5 cm) and a tip (x >= 9 cm) that the handle's box also holds.
const char kBarRegions[] = R"(schema: 1
frame: object
default: body
parts:
  - label: tip
    regions:
      - all:
          - halfspace: {normal: [2, 0, 0], offset: 0.09}
          - sphere: {center: [0.1, 0.01, 0.01], radius: 0.05}
  - label: handle
    regions:
      - box: {min: [0.055, -1, -1], max: [1, 1, 1]}
)";

std::vector<TriangleMesh> Bar() {
  std::vector<TriangleMesh> pieces = {BoxMesh({0, 0, 0}, {0.05, 0.02, 0.02}),
                                      BoxMesh({0.05, 0, 0}, {0.1, 0.02, 0.02})};
  // Distinct names keep the pieces apart through an OBJ file.
  pieces[0].name = "convex_0";
  pieces[1].name = "convex_1";
  return pieces;
}

bool AllVerticesAtX(const TriangleMesh& mesh, int f, double x) {
  for (int i = 0; i < 3; ++i)
    if (mesh.vertices(0, mesh.faces(i, f)) != x) return false;
  return true;
}

TEST(PartRegionsTest, ParseErrorsNameFileLineAndKey) {
  // (document, substrings of the message)
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"schema: 1\nparts: []\nshape: box\n", {"line 3", "key 'shape'", "unknown key"}},
      {"schema: 1\nparts:\n  - lable: x\n", {"line 3", "key 'parts[0].lable'", "unknown key"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - sphere: {center: [0, 0, 0], "
       "radius: 1}\n  - label: b\n    regions:\n      - box: {min: [0, 0], max: [1, 1, 1]}\n",
       {"line 8", "key 'parts[1].regions[0].box.min'", "expected 3 numbers [x, y, z], found 2"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - cylinder: {radius: 1}\n",
       {"line 5", "key 'parts[0].regions[0].cylinder'", "unknown region type 'cylinder'",
        "known: all, box, halfspace, sphere"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - box: {min: [0, 0, x], max: [1, 1, "
       "1]}\n",
       {"key 'parts[0].regions[0].box.min[2]'", "expected a number, found 'x'"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - box: {min: [0, 2, 0], max: [1, 1, "
       "1]}\n",
       {"key 'parts[0].regions[0].box.max'", "expected max >= min"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - halfspace: {normal: [0, 0, 0], "
       "offset: 0}\n",
       {"key 'parts[0].regions[0].halfspace.normal'", "non-zero"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - halfspace: {normal: [0, 0, 1]}\n",
       {"key 'parts[0].regions[0].halfspace.offset'", "missing"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - all: []\n",
       {"key 'parts[0].regions[0].all'", "non-empty list of regions"}},
      {"schema: 1\nparts:\n  - label: a\n    regions:\n      - {box: {min: [0, 0, 0], max: [1, "
       "1, 1]}, sphere: {center: [0, 0, 0], radius: 1}}\n",
       {"key 'parts[0].regions[0]'", "expected one region"}},
      {"schema: 1\nparts:\n  - label: a\n", {"key 'parts[0].regions'", "missing"}},
      {"schema: 2\nparts: []\n", {"line 1", "key 'schema'", "expected 1, found '2'"}},
      {"schema: 1\nframe: world\nparts: []\n", {"key 'frame'", "expected 'object'"}},
      {"schema: 1\n", {"key 'parts'", "missing"}},
      {"schema: 1\nparts: [\n", {"malformed YAML"}},
  };
  ScratchDir dir("regions");
  for (const auto& [yaml, expected] : cases) {
    const fs::path path = dir.path() / "regions.yaml";
    WriteFile(path, yaml);
    const std::string error = ErrorOf([&] { gd::assets::ReadPartRegions(path); });
    EXPECT_NE(error.find(path.string()), std::string::npos) << error;
    for (const std::string& part : expected)
      EXPECT_NE(error.find(part), std::string::npos) << "'" << part << "' not in: " << error;
  }
}

TEST(PartRegionsTest, ParsesEveryRegionType) {
  const PartRegions regions = gd::assets::ParsePartRegions(kBarRegions, "bar.yaml");
  ASSERT_EQ(regions.rules.size(), 2u);
  EXPECT_EQ(regions.default_label, "body");
  EXPECT_EQ(regions.PartNames(), (std::vector<std::string>{"tip", "handle", "body"}));
  const gd::assets::PartRegion& all = regions.rules[0].regions[0];
  ASSERT_EQ(all.kind, gd::assets::PartRegion::Kind::kAll);
  ASSERT_EQ(all.all.size(), 2u);
  // The normal is made unit, so the offset stays metres along it.
  EXPECT_TRUE(all.all[0].normal.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_EQ(all.all[0].offset, 0.09);
  EXPECT_EQ(all.all[1].radius, 0.05);
  EXPECT_EQ(regions.rules[1].regions[0].max, Eigen::Vector3d(1, 1, 1));
}

TEST(PartRegionsTest, LabelsABoxMeshSplitIntoPieces) {
  const PartRegions regions = gd::assets::ParsePartRegions(kBarRegions, "bar.yaml");
  const std::vector<TriangleMesh> pieces = Bar();

  // Per face, by centroid: piece 0 is all body; in piece 1 the end cap at
  // x = 10 cm is the tip (the first rule wins over the handle's box), the
  // cap at x = 5 cm has its centroids at 5 cm, short of the handle, and the
  // four sides have theirs at 6.7 or 8.3 cm.
  std::vector<std::string> expected(12, "body");
  for (int f = 0; f < 12; ++f) {
    expected.push_back(AllVerticesAtX(pieces[1], f, 0.1)    ? "tip"
                       : AllVerticesAtX(pieces[1], f, 0.05) ? "body"
                                                            : "handle");
  }
  EXPECT_EQ(gd::assets::LabelMeshFaces(regions, pieces), expected);

  // Per piece, by area: piece 1 is 8 cm² handle against 2 cm² of tip and body.
  EXPECT_EQ(gd::assets::LabelMeshPieces(regions, pieces),
            (std::vector<std::string>{"body", "handle"}));
}

TEST(PartRegionsTest, PieceAreaTiesGoToTheEarlierRule) {
  // A unit square split along its diagonal into two triangles of equal
  // area, one labelled by the rule and one by the default.
  TriangleMesh square;
  square.vertices.resize(3, 4);
  square.vertices << 0, 1, 1, 0,  //
      0, 0, 1, 1,                 //
      0, 0, 0, 0;
  square.faces.resize(3, 2);
  square.faces << 0, 0,  //
      1, 2,              //
      2, 3;
  // Centroids (2/3, 1/3) and (1/3, 2/3): "below" holds the first one.
  const PartRegions regions = gd::assets::ParsePartRegions(
      "schema: 1\ndefault: above\nparts:\n  - label: below\n    regions:\n"
      "      - halfspace: {normal: [1, -1, 0], offset: 0}\n",
      "square.yaml");
  EXPECT_EQ(gd::assets::LabelMeshFaces(regions, {square}),
            (std::vector<std::string>{"below", "above"}));
  EXPECT_EQ(gd::assets::LabelMeshPieces(regions, {square}), std::vector<std::string>{"below"});
}

TEST(PartRegionsTest, LabelsASyntheticCloud) {
  const PartRegions regions = gd::assets::ParsePartRegions(
      "schema: 1\ndefault: body\nparts:\n"
      "  - label: rim\n    regions:\n      - sphere: {center: [0, 0, 0.1], radius: 0.02}\n"
      "  - label: handle\n    regions:\n"
      "      - box: {min: [0.03, -0.01, -0.03], max: [0.07, 0.01, 0.03]}\n"
      "      - halfspace: {normal: [-1, 0, 0], offset: 0.05}\n",
      "cloud.yaml");
  Eigen::Matrix3Xd p_O(3, 7);
  p_O << 0, 0.05, 0.07, 0.071, -0.05, 0, 0.01,  //
      0, 0, 0.01, 0, 0, 0, 0,                   //
      0, 0, -0.03, 0, 0, 0.1, 0.09;
  // Box faces and the half-space's plane belong to the region; the sphere
  // comes first; the point just outside the box falls to the default.
  EXPECT_EQ(gd::assets::LabelPoints(regions, p_O),
            (std::vector<std::string>{"body", "handle", "handle", "body", "handle", "rim", "rim"}));
}

TEST(PartRegionsTest, WithoutADefaultUnmatchedElementsAreAnError) {
  const PartRegions regions = gd::assets::ParsePartRegions(
      "schema: 1\nparts:\n  - label: top\n    regions:\n"
      "      - halfspace: {normal: [0, 0, 1], offset: 0.5}\n",
      "top.yaml");
  Eigen::Matrix3Xd p_O(3, 3);
  p_O << 0, 0, 0,  //
      0, 0, 0,     //
      1, 0.25, 0;
  const std::string error = ErrorOf([&] { gd::assets::LabelPoints(regions, p_O); });
  EXPECT_NE(error.find("top.yaml: 2 of 3 points match no part and there is no 'default'"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("point 1 at [0, 0, 0.25]"), std::string::npos) << error;
  const std::string piece_error = ErrorOf([&] {
    gd::assets::LabelMeshPieces(regions, {BoxMesh({0, 0, 0}, {1, 1, 1})});
  });
  EXPECT_NE(piece_error.find("top.yaml: piece 0 ('box'): the face"), std::string::npos)
      << piece_error;
}

TEST(PartLabelsTest, PerFaceRoundTripsAndChecksTheCount) {
  ScratchDir dir("part-labels");
  const fs::path path = dir.path() / "parts.json";
  gd::assets::PartLabels labels;
  labels.labels = {"body", "handle", "body", "lid \"top\""};
  labels.parts = {"handle", "body", "lid \"top\"", "unused"};
  gd::assets::WritePartLabels(path, labels, "face");
  EXPECT_EQ(gd::testing::ReadFile(path),
            "{\n  \"schema\": 1,\n  \"per\": \"face\",\n"
            "  \"parts\": [\"handle\", \"body\", \"lid \\\"top\\\"\", \"unused\"],\n"
            "  \"labels\": [\n    \"body\",\n    \"handle\",\n    \"body\",\n"
            "    \"lid \\\"top\\\"\"\n  ]\n}\n");
  const gd::assets::PartLabels read = gd::assets::ReadPartLabels(path, "face", 4);
  EXPECT_EQ(read.labels, labels.labels);
  EXPECT_EQ(read.parts, labels.parts);

  std::string error = ErrorOf([&] { gd::assets::ReadPartLabels(path, "face", 5); });
  EXPECT_NE(error.find(path.string()), std::string::npos) << error;
  EXPECT_NE(error.find("key 'labels': expected one label per face (5), found 4"), std::string::npos)
      << error;
  error = ErrorOf([&] { gd::assets::ReadPartLabels(path, "piece", 4); });
  EXPECT_NE(error.find("key 'per': expected \"piece\", found \"face\""), std::string::npos)
      << error;

  // Without parts, the distinct labels are written, sorted, as the reader defaults them.
  labels.parts.clear();
  gd::assets::WritePartLabels(path, labels, "point");
  EXPECT_EQ(gd::assets::ReadPartLabels(path, "point", 4).parts,
            (std::vector<std::string>{"body", "handle", "lid \"top\""}));
  labels.parts = {"body"};
  EXPECT_NE(ErrorOf([&] {
              gd::assets::WritePartLabels(path, labels, "face");
            }).find("label 'handle' is not in 'parts'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { gd::assets::WritePartLabels(path, labels, "vertex"); }).find("'per'"),
            std::string::npos);
}

TEST(PartRegionsTest, DatasetReadersTakeTheWrittenLabels) {
  ScratchDir dir("regions-datasets");
  const PartRegions regions = gd::assets::ParsePartRegions(kBarRegions, "bar.yaml");

  // DexGraspNet layout: per-piece labels beside decomposed.obj.
  const fs::path mesh = dir.path() / "dgn/meshdata/bar/coacd/decomposed.obj";
  fs::create_directories(mesh.parent_path());
  gd::assets::WriteObjGroups(mesh, Bar());
  gd::assets::PartLabels pieces;
  pieces.labels = gd::assets::LabelMeshPieces(regions, gd::assets::ReadMeshGroups(mesh));
  pieces.parts = regions.PartNames();
  gd::assets::WritePartLabels(mesh.parent_path() / "parts.json", pieces, "piece");
  const gd::assets::DexGraspNetObject object =
      gd::assets::DexGraspNetDataset(dir.path() / "dgn").LoadObject("bar");
  EXPECT_EQ(object.piece_labels, (std::vector<std::string>{"body", "handle"}));
  EXPECT_EQ(object.part_names, regions.PartNames());

  // TaskGrasp layout: regions in the centred frame; the scan's mean is
  // (1, 2, 3), so the point at x = 1.06 is the one in the handle's box.
  WriteFile(dir.path() / "tg/scans/001_bar/fused_pc_clean.npy",
            gd::testing::NpyF8("(3, 6)", {0.94, 2, 3, 0, 0, 0,  //
                                          1.0, 2, 3, 0, 0, 0,   //
                                          1.06, 2, 3, 0, 0, 0}));
  const TaskGraspDataset taskgrasp(dir.path() / "tg");
  gd::assets::PartLabels points;
  points.labels = gd::assets::LabelPoints(regions, taskgrasp.LoadCloud("001_bar").points);
  gd::assets::WritePartLabels(dir.path() / "tg/scans/001_bar/parts.json", points, "point");
  EXPECT_EQ(taskgrasp.LoadCloud("001_bar").point_labels,
            (std::vector<std::string>{"body", "body", "handle"}));
}

TEST(PartRegionsTest, RealMeshByAHalfSpaceMatchesADirectCount) {
  GD_REQUIRE_SHARED_DATA();
  const fs::path mesh_path =
      gd::testing::SharedDataDir() /
      "dexgraspnet_sample/meshdata/core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03/"
      "coacd/decomposed.obj";
  if (!fs::exists(mesh_path)) GTEST_SKIP() << mesh_path << " not found";
  const std::vector<TriangleMesh> pieces = gd::assets::ReadMeshGroups(mesh_path);
  ASSERT_GT(pieces.size(), 1u);
  const PartRegions regions = gd::assets::ParsePartRegions(
      "schema: 1\ndefault: lower\nparts:\n  - label: upper\n    regions:\n"
      "      - halfspace: {normal: [0, 0, 1], offset: 0.05}\n",
      "upper.yaml");
  const std::vector<std::string> labels = gd::assets::LabelMeshFaces(regions, pieces);
  size_t expected_upper = 0, total = 0, upper = 0;
  for (const TriangleMesh& piece : pieces) {
    for (int f = 0; f < piece.num_faces(); ++f, ++total) {
      double z = 0;
      for (int i = 0; i < 3; ++i) z += piece.vertices(2, piece.faces(i, f));
      expected_upper += z / 3 >= 0.05;
    }
  }
  ASSERT_EQ(labels.size(), total);
  for (const std::string& label : labels) upper += label == "upper";
  EXPECT_EQ(upper, expected_upper);
  EXPECT_GT(upper, 0u);
  EXPECT_LT(upper, total);
  // Every piece wholly above or below the plane takes that side's label.
  const std::vector<std::string> piece_labels = gd::assets::LabelMeshPieces(regions, pieces);
  ASSERT_EQ(piece_labels.size(), pieces.size());
  for (size_t k = 0; k < pieces.size(); ++k) {
    const double lo = pieces[k].vertices.row(2).minCoeff(),
                 hi = pieces[k].vertices.row(2).maxCoeff();
    if (lo >= 0.05) {
      EXPECT_EQ(piece_labels[k], "upper") << k;
    }
    if (hi < 0.05) {
      EXPECT_EQ(piece_labels[k], "lower") << k;
    }
  }
}

}  // namespace
