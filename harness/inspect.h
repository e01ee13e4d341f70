#pragma once

#include <filesystem>
#include <string>

#include "assets/hand_model.h"

namespace gd::harness {

// A human-readable account of what the readers make of `path`: a DexGraspNet
// tree (objects, pieces, vertices, bounds, part labels, grasp records and
// their scales), a folder of objects or one object folder (form, unit and
// where it came from, pieces, parts, tasks, mass, hull excess, warnings), a
// mesh file (its groups) or a grasp record file. `annotations` is read as a
// benchmark's. Throws gd::InputError naming the file and what is wrong.
std::string InspectAssets(const std::filesystem::path& path,
                          const std::filesystem::path& annotations = {});

// The same for a hand: its source, root, joints and limits, fingertips,
// grasp frame, contact candidates, mass, and what loading repaired.
std::string InspectHand(const std::string& name_or_path,
                        const assets::HandLoadOptions& options = {});

}  // namespace gd::harness
