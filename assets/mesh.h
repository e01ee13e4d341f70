#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace gd::assets {

// A triangle mesh in its file's frame. Units are whatever the file holds;
// readers of datasets convert to metres.
struct TriangleMesh {
  std::string name;           // the OBJ group/object name, or the file stem
  Eigen::Matrix3Xd vertices;  // one column per vertex
  Eigen::Matrix3Xi faces;     // one column per triangle, counter-clockwise seen from outside

  int num_vertices() const { return static_cast<int>(vertices.cols()); }
  int num_faces() const { return static_cast<int>(faces.cols()); }
  Eigen::AlignedBox3d Bounds() const;
};

struct MeshReadOptions {
  // Assimp cannot be stopped inside a reader, and a malformed file can make
  // it spin: the file is read in a forked child process, killed after this
  // many seconds (the file is then refused). 0 reads in this process (the
  // fuzz targets, where the sanitizers must see the reader).
  double time_limit_s = 60;
  // false keeps the file's own vertex list where the reader has one (PLY):
  // coincident vertices of touching bodies stay apart. The OBJ and STL
  // readers give every face its own corners unless they are joined.
  bool join_identical_vertices = true;
};

// Reads OBJ, STL (binary or ASCII), PLY and the other formats assimp knows.
// Each OBJ object/group becomes its own mesh, in file order (DexGraspNet's
// decomposed.obj keeps one CoACD convex piece per `o convex_i` group).
// Throws gd::InputError naming the file when it cannot be read, is malformed
// (face indices out of range, no triangles), takes longer than the time
// limit, or crashes the reader.
std::vector<TriangleMesh> ReadMeshGroups(const std::filesystem::path& path,
                                         const MeshReadOptions& options = {});

// Reads a file as one mesh, with every group merged.
TriangleMesh ReadMesh(const std::filesystem::path& path, const MeshReadOptions& options = {});

// Writes meshes as one OBJ file with an `o <name>` group each.
void WriteObjGroups(const std::filesystem::path& path, const std::vector<TriangleMesh>& meshes);

// The capsule around segment a–b (metres) with `radius`: a closed, outward-
// wound surface of two hemispheres and a cylinder, `segments` around the axis
// and segments / 4 rings per hemisphere, for rendering and contact tests of
// capsule skins. Vertices lie on the exact surface.
TriangleMesh CapsuleMesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                         int segments = 16);

// MuJoCo's binary .msh format (vertex and face counts, float32 vertices, int32
// faces): exact, fast to parse, and read from a VFS without a temporary file.
std::string EncodeMsh(const TriangleMesh& mesh);

}  // namespace gd::assets
