#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"

namespace gd::assets {

// Part labels made from geometric regions, for objects whose dataset ships
// none. A regions file (YAML, ours) holds ordered rules in the object frame O,
// metres (for TaskGrasp clouds: the centred frame the readers use):
//
//   schema: 1
//   frame: object          # the only frame there is; optional
//   default: body          # optional: the label of elements no rule matches
//   parts:                 # first matching part wins
//     - label: handle
//       regions:           # a part matches when any of its regions does
//         - box: {min: [x, y, z], max: [x, y, z]}
//         - halfspace: {normal: [x, y, z], offset: d}   # n̂·p >= d, n̂ = normal / |normal|
//         - sphere: {center: [x, y, z], radius: r}
//         - all: [region, ...]                         # the intersection
//
// Boundaries belong to the region. Without `default`, an element that no rule
// matches is an error (a silently mislabelled element would skew PIA).
struct PartRegion {
  enum class Kind { kBox, kHalfspace, kSphere, kAll };
  Kind kind = Kind::kBox;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();  // box, m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();                             // halfspace, unit
  double offset = 0;                                 // halfspace, m along the normal
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // sphere, m
  double radius = 0;                                 // sphere, m
  std::vector<PartRegion> all;                       // kAll: every one must contain the point

  bool Contains(const Eigen::Vector3d& p_O) const;
};

struct PartRule {
  std::string label;
  std::vector<PartRegion> regions;
};

struct PartRegions {
  std::string source;  // the file, for messages
  std::vector<PartRule> rules;
  std::optional<std::string> default_label;

  // The label of the first rule with a region containing p_O, else the
  // default; nullopt when neither applies.
  std::optional<std::string> LabelOf(const Eigen::Vector3d& p_O) const;
  // Every label the rules can give, in rule order, then the default; no repeats.
  std::vector<std::string> PartNames() const;
};

// Reads and checks a regions file. Throws gd::InputError naming the file, the
// line and the key path (`parts[1].regions[0].box.min`), with what was
// expected and what was found.
PartRegions ReadPartRegions(const std::filesystem::path& path);
// As ReadPartRegions, for the text of a file; `source` starts the messages.
PartRegions ParsePartRegions(const std::string& yaml, const std::string& source);

// The label of each point (one column each, frame O, metres).
std::vector<std::string> LabelPoints(const PartRegions& regions, const Eigen::Matrix3Xd& p_O);

// The label of each triangle, by its centroid, in file order over all pieces
// (the order of a "per": "face" parts.json).
std::vector<std::string> LabelMeshFaces(const PartRegions& regions,
                                        const std::vector<TriangleMesh>& pieces_O);

// The label of each piece: the label that covers the largest area of its
// surface, each triangle labelled by its centroid (a piece's vertex mean
// would follow its tessellation, and may lie in no region for a curved
// piece); ties go to the earlier rule, the default last. A piece without
// area takes the label of its vertex mean.
std::vector<std::string> LabelMeshPieces(const PartRegions& regions,
                                         const std::vector<TriangleMesh>& pieces_O);

}  // namespace gd::assets
