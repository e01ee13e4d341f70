#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace gd::assets {

// A part label per element of an object, from `parts.json` (ours):
//   {"schema": 1, "per": "piece" | "point", "labels": [one per element], "parts": [names]}
// Meshes label their convex pieces, point clouds their points; "parts" is
// optional (default: the distinct labels, sorted) and every label must be in it.
struct PartLabels {
  std::vector<std::string> labels;
  std::vector<std::string> parts;
};

// Reads and checks `path`: `per` must be `expected_per` and there must be
// `expected_count` labels. Throws gd::InputError naming the file and key.
PartLabels ReadPartLabels(const std::filesystem::path& path, const std::string& expected_per,
                          size_t expected_count);

}  // namespace gd::assets
