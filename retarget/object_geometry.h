#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/observation.h"

namespace gd::retarget {

// An object as convex pieces (frame O, m), for the refinement stages:
// closest surface points, and line clipping against the pieces' face planes.
class ConvexObject {
 public:
  ConvexObject(const std::vector<assets::TriangleMesh>& pieces_O,
               const std::vector<std::string>& labels);

  // The closest point on the surface of the pieces labelled `part` ("" =
  // all) and its distance (m).
  Eigen::Vector3d ClosestOnPart(const Eigen::Vector3d& p_O, const std::string& part,
                                double* distance = nullptr) const;

  // Where the line p + λ a crosses piece i: entry and exit λ with the face
  // normals there; false when it misses.
  struct Crossing {
    int piece = -1;
    double enter = 0, exit = 0;
    Eigen::Vector3d enter_normal, exit_normal;
  };
  std::vector<Crossing> Cross(const Eigen::Vector3d& p_O, const Eigen::Vector3d& a) const;

  const std::vector<std::string>& labels() const { return labels_; }

 private:
  struct Piece {
    std::vector<Eigen::Vector3d> normals;
    std::vector<double> offsets;  // n · x = offset on the face
    assets::TriangleMesh mesh;
  };
  std::vector<Piece> pieces_;
  std::vector<std::string> labels_;
};

// What the views tell of the object's shape: per view and cell of cell_px ×
// cell_px pixels of its mask, the frustum of the cell's rays from its nearest
// depth to `thickness` behind its farthest (at most max_span beyond the
// nearest: a cell across a depth edge keeps its front). The pieces (W, via
// each view's X_WC) cover the visible surface and a shell behind it; what no
// camera sees is left empty, so a finger wrapped behind the object meets no
// phantom volume there.
struct ObservedGeometryOptions {
  int cell_px = 4;
  int min_pixels = 3;       // of the cell's pixels on the mask with depth
  double thickness = 0.01;  // m
  double max_span = 0.02;   // m
};
struct ObservedPieces {
  std::vector<assets::TriangleMesh> pieces_W;
  // Per piece: most of the cell's object pixels are on its view's part mask.
  std::vector<bool> on_part_mask;
};
// `part_masks`: per view (Observation::Views order), nonzero on the part, of
// the view's size; empty: on_part_mask all false. Throws gd::InputError when
// their number or sizes do not fit the views.
ObservedPieces ObservePieces(const ObservedGeometryOptions& options,
                             const assets::Observation& observation,
                             const std::vector<std::vector<uint8_t>>& part_masks = {});

// Labels `pieces` by touch: `part` for those within `distance` (m) of one of
// `points` (a demonstrated hand's contacts), "" for the others.
std::vector<std::string> LabelByTouch(const std::vector<assets::TriangleMesh>& pieces,
                                      const std::vector<Eigen::Vector3d>& points,
                                      const std::string& part, double distance);

}  // namespace gd::retarget
