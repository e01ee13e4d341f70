#pragma once

// Readers of other methods' published grasp outputs, each turning one file
// into our imported-grasp lines (assets/imported_grasps.h) so that the
// `imported` method scores them as a row (docs/imported.md). The layouts are
// those the methods' public code writes; nothing of the methods runs here.
//
//   dexgys       DexGYS's raw_results.json / matched_results.json: 28-vectors
//                [t, axis-angle, 22 Shadow joints] in the object mesh's
//                bounding-box-centred frame (needs the objects for the centre)
//   dexdiffuser  DexDiffuser's res_diffuser.pkl: sample_qpos per object code,
//                25-vectors [t, 6-D rotation, 16 Allegro joints]
//   unidexgrasp  UniDexGrasp's grasp dataset (datasetv4.1/<a>/<b>/NNNNN.npz:
//                a qpos dict and the inverse object scale), a file or folder
//   dexgraspnet  DexGraspNet records (dataset/<code>.npy) of any hand
//   graspmolmo   GraspMolmo's TaskGrasp evaluation JSON (pred_grasp_id per
//                object-view-task)
//   gcngrasp     GCNGrasp's results2_ap/results.pkl (GraspGPT and
//                FoundationGrasp write the same): a probability per test line
//                of a TaskGrasp split file, in that file's order

#include <filesystem>
#include <string>
#include <vector>

#include "assets/imported_grasps.h"

namespace gd::assets {

struct GraspFormatOptions {
  // The hand each line is for; empty: the format's own (shadow, allegro) or,
  // where the format names none, any hand.
  std::string hand;
  // dexgys: an object set (assets/object_set.h) holding each obj_id's mesh.
  std::filesystem::path objects;
  // gcngrasp: the split file the predictions were made on (test_split.txt).
  std::filesystem::path split;
  // dexgraspnet: the records' object code; empty: the file's stem.
  std::string object;
  // graspmolmo: which fold's results; empty: the only one.
  std::string fold;
};

struct GraspFormatResult {
  std::vector<ImportedGrasp> grasps;
  // Records that give no grasp (GraspMolmo's null prediction), one line each.
  std::vector<std::string> skipped;
};

struct GraspFormat {
  std::string name;
  std::string description;
  // Throws gd::InputError naming the file, the record and the key, with what
  // was expected and what was found.
  GraspFormatResult (*read)(const std::filesystem::path& path, const GraspFormatOptions& options);
};

const std::vector<GraspFormat>& GraspFormats();
// Throws gd::InputError listing the formats there are.
const GraspFormat& FindGraspFormat(const std::string& name);

// R from DexDiffuser's 6-D rotation (R's first two columns), treating both
// columns alike before the cross product (its robust decoding).
Eigen::Matrix3d RotationFromTwoColumns(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace gd::assets
