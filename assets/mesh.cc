#include "assets/mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <assimp/Importer.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "assets/error.h"

namespace gd::assets {
namespace {

TriangleMesh ConvertMesh(const aiMesh& in, const std::string& name,
                         const std::filesystem::path& path) {
  TriangleMesh out;
  out.name = name;
  out.vertices.resize(3, in.mNumVertices);
  for (unsigned i = 0; i < in.mNumVertices; ++i) {
    out.vertices.col(i) << in.mVertices[i].x, in.mVertices[i].y, in.mVertices[i].z;
  }
  int num_triangles = 0;
  for (unsigned f = 0; f < in.mNumFaces; ++f) num_triangles += in.mFaces[f].mNumIndices == 3;
  out.faces.resize(3, num_triangles);
  int t = 0;
  for (unsigned f = 0; f < in.mNumFaces; ++f) {
    const aiFace& face = in.mFaces[f];
    if (face.mNumIndices != 3) continue;  // points and lines carry no surface
    for (int k = 0; k < 3; ++k) {
      if (face.mIndices[k] >= in.mNumVertices) {
        throw InputError(
            fmt::format("{}: group '{}': face {} refers to vertex {}, but there are {}",
                        path.string(), name, f, face.mIndices[k], in.mNumVertices));
      }
      out.faces(k, t) = static_cast<int>(face.mIndices[k]);
    }
    ++t;
  }
  return out;
}

// Appends `b` to `a`, offsetting b's face indices.
void Append(TriangleMesh& a, const TriangleMesh& b) {
  const int nv = a.num_vertices(), nf = a.num_faces();
  a.vertices.conservativeResize(3, nv + b.num_vertices());
  a.vertices.rightCols(b.num_vertices()) = b.vertices;
  a.faces.conservativeResize(3, nf + b.num_faces());
  a.faces.rightCols(b.num_faces()) = b.faces.array() + nv;
}

// A PLY header's element counts against the bytes that follow it: assimp
// allocates and loops over what the header declares, so a 75-byte file
// claiming 10⁸ vertices would take gigabytes and minutes. Each declared
// element needs at least its fixed-size properties in binary (a list at
// least its count), or two characters per property in ASCII. Files that
// are not PLY pass.
void CheckPlyDeclaredSizes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.substr(0, 3) != "ply") return;
  bool ascii = true;
  struct Element {
    std::string name;
    unsigned long long count = 0;
    unsigned long long min_bytes = 0;  // per element
  };
  std::vector<Element> elements;
  auto type_size = [](const std::string& type) -> int {
    if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
    if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
    if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
        type == "float32")
      return 4;
    if (type == "double" || type == "float64") return 8;
    return 1;  // unknown: assimp's to judge
  };
  for (int lines = 0; std::getline(in, line) && lines < 10000; ++lines) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "end_header") break;
    if (word == "format") {
      std::string format;
      words >> format;
      ascii = format == "ascii";
    } else if (word == "element") {
      Element element;
      words >> element.name >> element.count;
      elements.push_back(element);
    } else if (word == "property" && !elements.empty()) {
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type;
        words >> count_type;
        elements.back().min_bytes += ascii ? 2 : type_size(count_type);
      } else {
        elements.back().min_bytes += ascii ? 2 : type_size(type);
      }
    }
  }
  if (!in) return;  // no end_header: assimp reports the broken header
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return;
  const auto body = size - std::min<unsigned long long>(size, in.tellg());
  long double needed = 0;
  for (const Element& element : elements) {
    needed += static_cast<long double>(element.count) * element.min_bytes;
    if (needed > body) {
      throw InputError(fmt::format(
          "{}: the PLY header declares {} elements '{}', which need at least {:.0Lf} bytes, but "
          "{} bytes follow the header",
          path.string(), element.count, element.name, needed, body));
    }
  }
}

}  // namespace

Eigen::AlignedBox3d TriangleMesh::Bounds() const {
  Eigen::AlignedBox3d box;
  for (int i = 0; i < num_vertices(); ++i) box.extend(vertices.col(i));
  return box;
}

namespace {

std::vector<TriangleMesh> ReadMeshGroupsHere(const std::filesystem::path& path,
                                             const MeshReadOptions& options) {
  Assimp::Importer importer;
  // Keep faces as written (no normal or winding fix-ups), but share identical
  // vertices: the OBJ importer otherwise gives every face its own corners.
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate |
                         (options.join_identical_vertices ? aiProcess_JoinIdenticalVertices : 0) |
                         aiProcess_ValidateDataStructure | aiProcess_FindInvalidData);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(
        fmt::format("{}: cannot read mesh: {}", path.string(), importer.GetErrorString()));
  }

  // Groups in file order: the root's children for OBJ objects/groups, or the
  // root itself for single-object formats.
  std::vector<TriangleMesh> groups;
  auto visit = [&](const aiNode& node, auto&& self) -> void {
    if (node.mNumMeshes > 0) {
      TriangleMesh group;
      group.name = node.mName.length > 0 ? node.mName.C_Str() : path.stem().string();
      group.vertices.resize(3, 0);
      group.faces.resize(3, 0);
      for (unsigned m = 0; m < node.mNumMeshes; ++m) {
        if (node.mMeshes[m] >= scene->mNumMeshes) {
          throw InputError(fmt::format("{}: malformed scene graph", path.string()));
        }
        Append(group, ConvertMesh(*scene->mMeshes[node.mMeshes[m]], group.name, path));
      }
      if (group.num_faces() > 0) groups.push_back(std::move(group));
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) self(*node.mChildren[c], self);
  };
  visit(*scene->mRootNode, visit);
  if (groups.empty()) throw InputError(fmt::format("{}: the mesh has no triangles", path.string()));
  return groups;
}

// The child's answer on the pipe: 'E' and a message, or 'O' and per group its
// name, vertex and face counts and columns, in this machine's byte order.
void PutCount(std::string& out, uint64_t value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(value));
}
void TakeBytes(const std::string& in, size_t& at, void* to, size_t n) {
  if (in.size() - at < n) throw std::runtime_error("the mesh reader's answer is cut short");
  std::memcpy(to, in.data() + at, n);
  at += n;
}
uint64_t TakeCount(const std::string& in, size_t& at) {
  uint64_t value = 0;
  TakeBytes(in, at, &value, sizeof(value));
  return value;
}

std::string EncodeGroups(const std::vector<TriangleMesh>& groups) {
  std::string out = "O";
  PutCount(out, groups.size());
  for (const TriangleMesh& group : groups) {
    PutCount(out, group.name.size());
    out += group.name;
    PutCount(out, group.vertices.cols());
    out.append(reinterpret_cast<const char*>(group.vertices.data()),
               group.vertices.size() * sizeof(double));
    PutCount(out, group.faces.cols());
    out.append(reinterpret_cast<const char*>(group.faces.data()), group.faces.size() * sizeof(int));
  }
  return out;
}

std::vector<TriangleMesh> DecodeGroups(const std::string& in) {
  size_t at = 1;
  std::vector<TriangleMesh> groups(TakeCount(in, at));
  for (TriangleMesh& group : groups) {
    group.name.resize(TakeCount(in, at));
    TakeBytes(in, at, group.name.data(), group.name.size());
    group.vertices.resize(3, static_cast<Eigen::Index>(TakeCount(in, at)));
    TakeBytes(in, at, group.vertices.data(), group.vertices.size() * sizeof(double));
    group.faces.resize(3, static_cast<Eigen::Index>(TakeCount(in, at)));
    TakeBytes(in, at, group.faces.data(), group.faces.size() * sizeof(int));
  }
  return groups;
}

// Assimp cannot be stopped inside a reader, so the reading runs in a forked
// child that is killed at the deadline; a crash inside assimp becomes this
// file's error too.
std::vector<TriangleMesh> ReadMeshGroupsInChild(const std::filesystem::path& path,
                                                const MeshReadOptions& options) {
  const double time_limit_s = options.time_limit_s;
  int fds[2];
  // Close-on-exec: a provider another thread starts meanwhile must not hold
  // the write end open (the answer's end would then wait for it).
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error(
        fmt::format("{}: cannot read the mesh: pipe: {}", path.string(), std::strerror(errno)));
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(
        fmt::format("{}: cannot read the mesh: fork: {}", path.string(), std::strerror(errno)));
  }
  if (child == 0) {
    ::close(fds[0]);
    std::string answer;
    try {
      answer = EncodeGroups(ReadMeshGroupsHere(path, options));
    } catch (const std::exception& e) {
      answer = std::string("E") + e.what();
    }
    for (size_t at = 0; at < answer.size();) {
      const ssize_t n = ::write(fds[1], answer.data() + at, answer.size() - at);
      if (n <= 0) ::_exit(1);
      at += static_cast<size_t>(n);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(time_limit_s));
  std::string answer;
  bool timed_out = false;
  for (char buffer[1 << 16];;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd poll_fd{fds[0], POLLIN, 0};
    const int ready = left.count() > 0 ? ::poll(&poll_fd, 1, static_cast<int>(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) {
      timed_out = true;
      break;
    }
    const ssize_t n = ::read(fds[0], buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    answer.append(buffer, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throw InputError(fmt::format("{}: reading the mesh took longer than {:g} s; refused",
                                 path.string(), time_limit_s));
  }
  if (WIFSIGNALED(status)) {
    throw InputError(fmt::format("{}: the mesh reader (assimp) crashed on this file (signal {})",
                                 path.string(), WTERMSIG(status)));
  }
  if (answer.empty()) {
    throw std::runtime_error(fmt::format("{}: the mesh reader gave no answer (exit status {})",
                                         path.string(),
                                         WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  if (answer[0] == 'E') throw InputError(answer.substr(1));
  return DecodeGroups(answer);
}

}  // namespace

std::vector<TriangleMesh> ReadMeshGroups(const std::filesystem::path& path,
                                         const MeshReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(fmt::format("{}: mesh file not found", path.string()));
  }
  CheckPlyDeclaredSizes(path);
  return options.time_limit_s > 0 ? ReadMeshGroupsInChild(path, options)
                                  : ReadMeshGroupsHere(path, options);
}

TriangleMesh ReadMesh(const std::filesystem::path& path, const MeshReadOptions& options) {
  std::vector<TriangleMesh> groups = ReadMeshGroups(path, options);
  TriangleMesh merged = std::move(groups.front());
  for (size_t i = 1; i < groups.size(); ++i) Append(merged, groups[i]);
  merged.name = path.stem().string();
  return merged;
}

void WriteObjGroups(const std::filesystem::path& path, const std::vector<TriangleMesh>& meshes) {
  std::string text;
  int offset = 1;  // OBJ indices are 1-based and global across groups
  for (const TriangleMesh& mesh : meshes) {
    text += fmt::format("o {}\n", mesh.name);
    for (int i = 0; i < mesh.num_vertices(); ++i) {
      text += fmt::format("v {:.9g} {:.9g} {:.9g}\n", mesh.vertices(0, i), mesh.vertices(1, i),
                          mesh.vertices(2, i));
    }
    for (int f = 0; f < mesh.num_faces(); ++f) {
      text += fmt::format("f {} {} {}\n", mesh.faces(0, f) + offset, mesh.faces(1, f) + offset,
                          mesh.faces(2, f) + offset);
    }
    offset += mesh.num_vertices();
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw InputError(fmt::format("{}: cannot write", path.string()));
}

std::string EncodeMsh(const TriangleMesh& mesh) {
  const int32_t header[4] = {mesh.num_vertices(), 0, 0, mesh.num_faces()};
  std::string bytes(sizeof(header) + sizeof(float) * 3 * mesh.num_vertices() +
                        sizeof(int32_t) * 3 * mesh.num_faces(),
                    '\0');
  char* p = bytes.data();
  std::memcpy(p, header, sizeof(header));
  p += sizeof(header);
  for (int i = 0; i < mesh.num_vertices(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const float v = static_cast<float>(mesh.vertices(k, i));
      std::memcpy(p, &v, sizeof(v));
      p += sizeof(v);
    }
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int32_t v = mesh.faces(k, f);
      std::memcpy(p, &v, sizeof(v));
      p += sizeof(v);
    }
  }
  return bytes;
}

TriangleMesh CapsuleMesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                         int segments) {
  if (!(radius > 0) || segments < 4) {
    throw InputError(fmt::format("capsule: expected radius > 0 and >= 4 segments, found {} and {}",
                                 radius, segments));
  }
  Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  axis = length > 1e-12 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  const int rings = std::max(1, segments / 4);  // per hemisphere, pole excluded
  // Latitude rows from the pole behind a to the pole beyond b; each row is a
  // circle of `segments` vertices around its centre on the axis.
  std::vector<std::pair<Eigen::Vector3d, double>> rows;  // (centre, circle radius)
  for (int k = rings - 1; k >= 0; --k) {
    const double phi = M_PI / 2 * k / rings;  // 0 at the equator
    rows.emplace_back(a - radius * std::sin(phi) * axis, radius * std::cos(phi));
  }
  for (int k = 0; k < rings; ++k) {
    const double phi = M_PI / 2 * k / rings;
    rows.emplace_back(b + radius * std::sin(phi) * axis, radius * std::cos(phi));
  }
  TriangleMesh mesh;
  mesh.name = "capsule";
  const int n_rows = static_cast<int>(rows.size());
  mesh.vertices.resize(3, n_rows * segments + 2);
  for (int r = 0; r < n_rows; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double theta = 2 * M_PI * s / segments;
      mesh.vertices.col(r * segments + s) =
          rows[r].first + rows[r].second * (std::cos(theta) * u + std::sin(theta) * w);
    }
  }
  const int pole_a = n_rows * segments, pole_b = pole_a + 1;
  mesh.vertices.col(pole_a) = a - radius * axis;
  mesh.vertices.col(pole_b) = b + radius * axis;
  std::vector<Eigen::Vector3i> faces;
  // u, w, axis is right-handed, so (s, s+1) runs anticlockwise seen from +axis.
  for (int s = 0; s < segments; ++s) {
    const int s1 = (s + 1) % segments;
    faces.emplace_back(pole_a, s1, s);
    for (int r = 0; r + 1 < n_rows; ++r) {
      const int i0 = r * segments + s, i1 = r * segments + s1;
      const int j0 = (r + 1) * segments + s, j1 = (r + 1) * segments + s1;
      faces.emplace_back(i0, i1, j1);
      faces.emplace_back(i0, j1, j0);
    }
    const int last = (n_rows - 1) * segments;
    faces.emplace_back(last + s, last + s1, pole_b);
  }
  mesh.faces.resize(3, static_cast<Eigen::Index>(faces.size()));
  for (size_t f = 0; f < faces.size(); ++f) mesh.faces.col(static_cast<Eigen::Index>(f)) = faces[f];
  return mesh;
}

}  // namespace gd::assets
