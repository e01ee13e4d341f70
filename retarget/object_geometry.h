#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "assets/mesh.h"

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

}  // namespace gd::retarget
