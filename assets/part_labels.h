#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "assets/mesh.h"

namespace gd::assets {

// A part label per element of an object, from `parts.json` (ours):
//   {"schema": 1, "per": "piece" | "face" | "point", "parts": [names],
//    "labels": [one per element]}
// Meshes label their convex pieces ("piece") or their triangles ("face": in
// file order over all pieces, piece 0's faces first), point clouds their
// points ("point"). "parts" is optional (default: the distinct labels, sorted)
// and every label must be in it.
struct PartLabels {
  std::string per;  // "piece", "face" or "point"
  std::vector<std::string> labels;
  std::vector<std::string> parts;
};

// Reads and checks `path`: `per` must be `expected_per` and there must be
// `expected_count` labels. Throws gd::InputError naming the file and key.
PartLabels ReadPartLabels(const std::filesystem::path& path, const std::string& expected_per,
                          size_t expected_count);

// A mesh's labels, per piece or per face, whichever the file says; the
// count is checked against `pieces` accordingly.
PartLabels ReadMeshPartLabels(const std::filesystem::path& path,
                              const std::vector<TriangleMesh>& pieces);

// Writes `labels` in the format above, one label per line so that files diff
// well; "parts" is written as given, or as the distinct labels, sorted, when
// empty. Throws gd::InputError for an unknown `per`, a label missing from a
// non-empty `parts`, or a file that cannot be written.
void WritePartLabels(const std::filesystem::path& path, const PartLabels& labels,
                     const std::string& per);

}  // namespace gd::assets
