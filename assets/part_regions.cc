#include "assets/part_regions.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "assets/error.h"
#include "assets/io.h"
#include "assets/yaml_input.h"

namespace gd::assets {
namespace {

// Reads one regions document; every message names the source, the line and
// the key path.
class RegionsParser {
 public:
  explicit RegionsParser(std::string source) : source_(std::move(source)) {}

  PartRegions Parse(const YAML::Node& root) {
    PartRegions regions;
    regions.source = source_;
    if (!root.IsMap()) Fail(root, "", "expected a mapping at the top");
    CheckKeys(root, "", {"schema", "frame", "default", "parts"});
    if (!root["schema"]) Fail(root, "schema", "missing (expected 1)");
    if (Scalar(root["schema"], "schema", "1") != "1") {
      Fail(root["schema"], "schema", fmt::format("expected 1, found '{}'", Dump(root["schema"])));
    }
    if (root["frame"] && Scalar(root["frame"], "frame", "object") != "object") {
      Fail(root["frame"], "frame",
           fmt::format("expected 'object' (metres, the object's own frame), found '{}'",
                       Dump(root["frame"])));
    }
    if (root["default"]) regions.default_label = Label(root["default"], "default");
    const YAML::Node parts = root["parts"];
    if (!parts) Fail(root, "parts", "missing (expected a list of parts)");
    if (!parts.IsSequence()) Fail(parts, "parts", "expected a list of parts");
    for (size_t i = 0; i < parts.size(); ++i) {
      const std::string path = fmt::format("parts[{}]", i);
      const YAML::Node part = parts[i];
      CheckKeys(part, path, {"label", "regions"});
      PartRule rule;
      if (!part["label"]) Fail(part, path + ".label", "missing");
      rule.label = Label(part["label"], path + ".label");
      rule.regions = RegionList(part["regions"], part, path + ".regions");
      regions.rules.push_back(std::move(rule));
    }
    return regions;
  }

 private:
  // The shared YAML messages (yaml_input.h), bound to this file.
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path,
                         const std::string& message) const {
    FailAtKey(source_, node, path, message);
  }
  static std::string Dump(const YAML::Node& node) { return YamlText(node); }
  void CheckKeys(const YAML::Node& map, const std::string& path,
                 const std::set<std::string>& known) const {
    CheckYamlKeys(map, known, source_, path);
  }

  std::string Scalar(const YAML::Node& node, const std::string& path, const char* expected) const {
    if (!node.IsScalar())
      Fail(node, path, fmt::format("expected {}, found '{}'", expected, Dump(node)));
    return node.Scalar();
  }

  std::string Label(const YAML::Node& node, const std::string& path) const {
    const std::string label = Scalar(node, path, "a label");
    if (label.empty()) Fail(node, path, "expected a label, found an empty string");
    return label;
  }

  double Number(const YAML::Node& node, const YAML::Node& parent, const std::string& path) const {
    // A missing key's node has no position: name the line of its parent.
    if (!node) Fail(parent, path, "missing (expected a number, metres)");
    double value = 0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      Fail(node, path, fmt::format("expected a number, found '{}'", Dump(node)));
    }
    if (!std::isfinite(value))
      Fail(node, path, fmt::format("expected a finite number, found '{}'", Dump(node)));
    return value;
  }

  Eigen::Vector3d Vector(const YAML::Node& node, const YAML::Node& parent,
                         const std::string& path) const {
    if (!node) Fail(parent, path, "missing (expected [x, y, z], metres)");
    if (!node.IsSequence() || node.size() != 3) {
      Fail(node, path,
           node.IsSequence() ? fmt::format("expected 3 numbers [x, y, z], found {}", node.size())
                             : fmt::format("expected 3 numbers [x, y, z], found '{}'", Dump(node)));
    }
    return {Number(node[0], node, path + "[0]"), Number(node[1], node, path + "[1]"),
            Number(node[2], node, path + "[2]")};
  }

  std::vector<PartRegion> RegionList(const YAML::Node& node, const YAML::Node& parent,
                                     const std::string& path) const {
    if (!node) Fail(parent, path, "missing (expected a list of regions)");
    if (!node.IsSequence() || node.size() == 0) {
      Fail(node, path, fmt::format("expected a non-empty list of regions, found '{}'", Dump(node)));
    }
    std::vector<PartRegion> list;
    for (size_t i = 0; i < node.size(); ++i)
      list.push_back(Region(node[i], fmt::format("{}[{}]", path, i)));
    return list;
  }

  PartRegion Region(const YAML::Node& node, const std::string& path) const {
    static const std::set<std::string> kTypes = {"all", "box", "halfspace", "sphere"};
    if (!node.IsMap() || node.size() != 1) {
      Fail(node, path,
           fmt::format("expected one region, a mapping with one of {}, found '{}'",
                       fmt::join(kTypes, ", "), Dump(node)));
    }
    const std::string type =
        node.begin()->first.IsScalar() ? node.begin()->first.Scalar() : Dump(node.begin()->first);
    const YAML::Node body = node.begin()->second;
    const std::string at = path + "." + type;
    if (!kTypes.count(type)) {
      Fail(node.begin()->first, at,
           fmt::format("unknown region type '{}' (known: {})", type, fmt::join(kTypes, ", ")));
    }
    PartRegion region;
    if (type == "all") {
      region.kind = PartRegion::Kind::kAll;
      region.all = RegionList(body, node, at);
    } else if (type == "box") {
      region.kind = PartRegion::Kind::kBox;
      CheckKeys(body, at, {"min", "max"});
      region.min = Vector(body["min"], body, at + ".min");
      region.max = Vector(body["max"], body, at + ".max");
      if ((region.min.array() > region.max.array()).any()) {
        Fail(body, at + ".max",
             fmt::format("expected max >= min in every coordinate, found min [{}], max [{}]",
                         fmt::join(region.min, ", "), fmt::join(region.max, ", ")));
      }
    } else if (type == "halfspace") {
      region.kind = PartRegion::Kind::kHalfspace;
      CheckKeys(body, at, {"normal", "offset"});
      const Eigen::Vector3d normal = Vector(body["normal"], body, at + ".normal");
      if (normal.norm() < 1e-12) Fail(body["normal"], at + ".normal", "expected a non-zero vector");
      region.normal = normal.normalized();
      region.offset = Number(body["offset"], body, at + ".offset");
    } else {
      region.kind = PartRegion::Kind::kSphere;
      CheckKeys(body, at, {"center", "radius"});
      region.center = Vector(body["center"], body, at + ".center");
      region.radius = Number(body["radius"], body, at + ".radius");
      if (region.radius < 0) {
        Fail(body["radius"], at + ".radius",
             fmt::format("expected a radius >= 0, found {}", region.radius));
      }
    }
    return region;
  }

  std::string source_;
};

// Labels elements at `p_O`, or throws naming the unmatched ones.
std::vector<std::string> LabelAll(const PartRegions& regions, const Eigen::Matrix3Xd& p_O,
                                  const char* element) {
  std::vector<std::string> labels;
  labels.reserve(p_O.cols());
  Eigen::Index unmatched = 0, first = -1;
  for (Eigen::Index i = 0; i < p_O.cols(); ++i) {
    std::optional<std::string> label = regions.LabelOf(p_O.col(i));
    if (!label) {
      if (unmatched++ == 0) first = i;
      labels.emplace_back();
    } else {
      labels.push_back(std::move(*label));
    }
  }
  if (unmatched > 0) {
    throw InputError(fmt::format(
        "{}: {} of {} {}s match no part and there is no 'default' (the first: {} {} at [{:.4g}] m)",
        regions.source, unmatched, p_O.cols(), element, element, first,
        fmt::join(p_O.col(first), ", ")));
  }
  return labels;
}

Eigen::Matrix3Xd FaceCentroids(const TriangleMesh& mesh) {
  Eigen::Matrix3Xd centroids(3, mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    centroids.col(f) = (mesh.vertices.col(mesh.faces(0, f)) + mesh.vertices.col(mesh.faces(1, f)) +
                        mesh.vertices.col(mesh.faces(2, f))) /
                       3;
  }
  return centroids;
}

double FaceArea(const TriangleMesh& mesh, int f) {
  const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, f));
  return 0.5 * (mesh.vertices.col(mesh.faces(1, f)) - a)
                   .cross(mesh.vertices.col(mesh.faces(2, f)) - a)
                   .norm();
}

}  // namespace

bool PartRegion::Contains(const Eigen::Vector3d& p_O) const {
  switch (kind) {
    case Kind::kBox:
      return (p_O.array() >= min.array()).all() && (p_O.array() <= max.array()).all();
    case Kind::kHalfspace:
      return normal.dot(p_O) >= offset;
    case Kind::kSphere:
      return (p_O - center).squaredNorm() <= radius * radius;
    case Kind::kAll:
      return std::all_of(all.begin(), all.end(),
                         [&](const PartRegion& region) { return region.Contains(p_O); });
  }
  return false;
}

std::optional<std::string> PartRegions::LabelOf(const Eigen::Vector3d& p_O) const {
  for (const PartRule& rule : rules) {
    for (const PartRegion& region : rule.regions)
      if (region.Contains(p_O)) return rule.label;
  }
  return default_label;
}

std::vector<std::string> PartRegions::PartNames() const {
  std::vector<std::string> names;
  const auto add = [&](const std::string& name) {
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  };
  for (const PartRule& rule : rules) add(rule.label);
  if (default_label) add(*default_label);
  return names;
}

PartRegions ParsePartRegions(const std::string& yaml, const std::string& source) {
  return RegionsParser(source).Parse(LoadYaml(yaml, source));
}

PartRegions ReadPartRegions(const std::filesystem::path& path) {
  return ParsePartRegions(ReadFileBytes(path), path.string());
}

std::vector<std::string> LabelPoints(const PartRegions& regions, const Eigen::Matrix3Xd& p_O) {
  return LabelAll(regions, p_O, "point");
}

std::vector<std::string> LabelMeshFaces(const PartRegions& regions,
                                        const std::vector<TriangleMesh>& pieces_O) {
  Eigen::Index total = 0;
  for (const TriangleMesh& piece : pieces_O) total += piece.num_faces();
  Eigen::Matrix3Xd centroids(3, total);
  Eigen::Index next = 0;
  for (const TriangleMesh& piece : pieces_O) {
    centroids.middleCols(next, piece.num_faces()) = FaceCentroids(piece);
    next += piece.num_faces();
  }
  return LabelAll(regions, centroids, "face");
}

std::vector<std::string> LabelMeshPieces(const PartRegions& regions,
                                         const std::vector<TriangleMesh>& pieces_O) {
  const std::vector<std::string> names = regions.PartNames();
  const auto label_or_throw = [&](const Eigen::Vector3d& p_O, size_t k, const std::string& what) {
    std::optional<std::string> label = regions.LabelOf(p_O);
    if (!label) {
      throw InputError(fmt::format(
          "{}: piece {} ('{}'): the {} at [{:.4g}] m matches no part and there is no 'default'",
          regions.source, k, pieces_O[k].name, what, fmt::join(p_O, ", ")));
    }
    return *label;
  };
  std::vector<std::string> labels;
  for (size_t k = 0; k < pieces_O.size(); ++k) {
    const TriangleMesh& piece = pieces_O[k];
    const Eigen::Matrix3Xd centroids = FaceCentroids(piece);
    std::vector<double> area(names.size(), 0.0);
    double total = 0;
    for (int f = 0; f < piece.num_faces(); ++f) {
      const std::string label = label_or_throw(centroids.col(f), k, fmt::format("face {}", f));
      const double a = FaceArea(piece, f);
      area[std::find(names.begin(), names.end(), label) - names.begin()] += a;
      total += a;
    }
    if (total > 0) {
      // max_element keeps the first of equal areas: the earlier rule.
      labels.push_back(names[std::max_element(area.begin(), area.end()) - area.begin()]);
    } else {
      labels.push_back(label_or_throw(piece.vertices.rowwise().mean(), k, "vertex mean"));
    }
  }
  return labels;
}

}  // namespace gd::assets
