#pragma once

// A folder of real objects, each in whatever form it ships (docs/objects.md):
// a DexGraspNet object folder (`coacd/decomposed.obj`), an object MJCF or
// URDF with its collision geoms, one mesh (`mesh.<ext>`, or the folder's only
// mesh file) split into its connected bodies, or convex pieces (OBJ groups,
// or one mesh file each). Everything is converted to metres in the object's
// own frame O at the reader; where the unit came from is kept, never guessed
// silently.

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/object_task.h"
#include "assets/scene.h"

namespace gd::assets {

// MuJoCo 2.2.2 collides a mesh piece through its convex hull: how much the
// hull adds to the piece's own volume (a handle's hole, a saw's frame).
struct PieceHull {
  double mesh_volume_m3 = 0;
  double hull_volume_m3 = 0;
  // (hull − mesh) / mesh: 0 for a convex piece.
  double Excess() const { return mesh_volume_m3 > 0 ? hull_volume_m3 / mesh_volume_m3 - 1 : 0; }
};

// Past this excess a piece is reported as a warning (docs/objects.md): its
// hull closes a concavity that a finger could otherwise reach.
inline constexpr double kHullExcessWarning = 0.10;

// One object as the reader found it.
struct RealObject {
  std::string code;                          // its folder relative to the set's root, '/'-separated
  std::string form;                          // "dexgraspnet", "mjcf", "urdf", "mesh", "pieces"
  std::vector<std::filesystem::path> files;  // the files read, for hashes and messages
  double meters_per_unit = 1;
  std::string unit_source;  // "PLY header of mesh.ply ('length unit = millimeters')", ...
  // Convex-hull pieces in O, metres: what the simulation collides.
  std::vector<TriangleMesh> pieces;
  std::string pieces_source;              // "3 connected bodies of mesh.ply", "49 files", ...
  std::vector<std::string> piece_labels;  // a part per piece, or empty
  std::vector<std::string> part_names;
  std::string labels_source;  // "parts.json (annotations)", "MJCF body names", ""
  std::optional<ObjectTasks> tasks;
  std::optional<MassProperties> mass;  // the object's own file's; nullopt: density
  std::string mass_source;
  std::vector<PieceHull> hulls;       // one per piece
  std::vector<std::string> warnings;  // hull excess, an assumed unit
};

// The length of one unit named in a file ("millimeters", "mm", "cm",
// "meters", "inch", ...) in metres; nullopt for a name it does not know.
std::optional<double> MetersPerUnit(const std::string& name);

// The "length unit = <name>" a PLY header's comment states (SolidWorks writes
// "comment SOLIDWORKS generated,length unit = millimeters"), in metres per
// unit; nullopt for a header without one. Throws gd::InputError naming the
// file and line for a unit it does not know or a header that never ends.
std::optional<double> PlyHeaderLengthUnit(const std::filesystem::path& path, std::string* stated);

// Inertia.yaml (the workshop tools' format, SI): OBJECT: {MASS kg,
// COM_WRT_MESH m, INERTIA_WRT_COM kg m², GRASP_WRT_MESH}; the grasp frame is
// not read. Throws gd::InputError naming the file, line and key for a
// missing or non-numeric value, an unsymmetric or unphysical tensor.
MassProperties ReadInertiaYaml(const std::filesystem::path& path);

// The bodies of `mesh`: its triangles grouped by shared vertices, each body a
// mesh of its own with only the vertices it uses, numbered in order of their
// lowest vertex index (as the workshop tools' segmentation labels are) and
// named "<mesh.name>#<k>". Read a PLY with join_identical_vertices off, so
// that bodies touching at coincident vertices stay apart. Unreferenced
// vertices are dropped. `source_faces`, when given, receives each body's
// faces' indices in `mesh`, body after body (labels made per face of the
// file follow its faces).
std::vector<TriangleMesh> SplitConnectedBodies(const TriangleMesh& mesh,
                                               std::vector<int>* source_faces = nullptr);

// Each piece's volume and the volume of the convex hull MuJoCo builds for it
// (its own qhull, read back from the compiled model's mesh graph).
std::vector<PieceHull> MeasureHulls(const std::vector<TriangleMesh>& pieces);

// Whether `folder` itself holds an object in a form below (a DexGraspNet
// object folder, an MJCF/URDF, meshes); false for a set of objects. An
// ambiguous folder counts as an object (its loading says why).
bool HoldsObject(const std::filesystem::path& folder);

// `root/<code>/`, with annotations (object.yaml, parts.json, regions.yaml,
// tasks.json) read from `annotations/<code>/` first, then beside the object.
class ObjectSet {
 public:
  // Throws gd::InputError when `root` is not a folder.
  explicit ObjectSet(std::filesystem::path root, std::filesystem::path annotations = {});

  const std::filesystem::path& root() const { return root_; }
  // Every folder under root (at any depth, sorted) that holds an object in a
  // form above; the folders inside an object are not searched.
  std::vector<std::string> ObjectCodes() const;
  // Throws gd::InputError naming the file and key for anything it cannot read.
  RealObject LoadObject(const std::string& code) const;

 private:
  std::filesystem::path root_, annotations_;
};

}  // namespace gd::assets
