#include "benchmarks/mini/mini_suite.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "assets/error.h"

namespace gd::benchmarks {
namespace {

using assets::TriangleMesh;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

// A convex polygon, counter-clockwise, no three consecutive vertices collinear
// (so a fan triangulation has no degenerate triangles).
using Polygon = std::vector<Vector2d>;

// Where a polygon lies: its (a, b) coordinates map to origin + a*u + b*v at
// height 0, and pieces extrude along u x v.
struct Frame {
  Vector3d origin;
  Vector3d u, v;
};
const Frame kAlongZ{Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY()};
const Frame kAlongX{Vector3d::Zero(), Vector3d::UnitY(), Vector3d::UnitZ()};

// The convex hull of `bottom` at height h0 and `top` at h1 > h0, for polygons
// of equal size whose corresponding edges are parallel (homothetic copies,
// rectangles, annular sectors at other radii). Each side of the hull is then
// the planar trapezoid between two corresponding edges, so the faces are known
// without a hull algorithm.
TriangleMesh Loft(const Frame& frame, const Polygon& bottom, double h0, const Polygon& top,
                  double h1) {
  const int n = static_cast<int>(bottom.size());
  const Vector3d w = frame.u.cross(frame.v);
  TriangleMesh mesh;
  mesh.vertices.resize(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    mesh.vertices.col(i) =
        frame.origin + bottom[i].x() * frame.u + bottom[i].y() * frame.v + h0 * w;
    mesh.vertices.col(n + i) = frame.origin + top[i].x() * frame.u + top[i].y() * frame.v + h1 * w;
  }
  mesh.faces.resize(3, 4 * n - 4);
  int f = 0;
  for (int i = 1; i + 1 < n; ++i) {
    mesh.faces.col(f++) << 0, i + 1, i;          // bottom cap, facing -w
    mesh.faces.col(f++) << n, n + i, n + i + 1;  // top cap, facing +w
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    mesh.faces.col(f++) << i, j, n + j;
    mesh.faces.col(f++) << i, n + j, n + i;
  }
  return mesh;
}

TriangleMesh Prism(const Frame& frame, const Polygon& polygon, double h0, double h1) {
  return Loft(frame, polygon, h0, polygon, h1);
}

Frame Shifted(const Frame& frame, const Vector3d& origin) { return {origin, frame.u, frame.v}; }

// Semi-axes a, b; vertices at multiples of 2*pi/n from the a axis, so for n a
// multiple of 4 the extents are exactly +-a and +-b.
Polygon Ellipse(double a, double b, int n) {
  Polygon p;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * k / n;
    p.emplace_back(a * std::cos(t), b * std::sin(t));
  }
  return p;
}

Polygon Circle(double r, int n) { return Ellipse(r, r, n); }

// Full sizes, centred.
Polygon Rect(double size_a, double size_b) {
  const double a = size_a / 2, b = size_b / 2;
  return {{-a, -b}, {a, -b}, {a, b}, {-a, b}};
}

// The piece of the ring r_in..r_out between angles t0 < t1: the outer arc in
// `outer_segments` chords, the inner side one chord (an arc there would be
// concave).
Polygon AnnularSector(double r_in, double r_out, double t0, double t1, int outer_segments) {
  Polygon p = {r_in * Vector2d(std::cos(t0), std::sin(t0))};
  for (int k = 0; k <= outer_segments; ++k) {
    const double t = t0 + (t1 - t0) * k / outer_segments;
    p.push_back(r_out * Vector2d(std::cos(t), std::sin(t)));
  }
  p.push_back(r_in * Vector2d(std::cos(t1), std::sin(t1)));
  return p;
}

// A wall of `count` wedges around the z axis, lofted from radii (r_in0, r_out0) at h0 to
// (r_in1, r_out1) at h1: straight walls when the radii match, flared otherwise.
std::vector<TriangleMesh> Wall(int count, double r_in0, double r_out0, double h0, double r_in1,
                               double r_out1, double h1) {
  std::vector<TriangleMesh> pieces;
  for (int k = 0; k < count; ++k) {
    const double t0 = 2 * kPi * k / count, t1 = 2 * kPi * (k + 1) / count;
    pieces.push_back(Loft(kAlongZ, AnnularSector(r_in0, r_out0, t0, t1, 2), h0,
                          AnnularSector(r_in1, r_out1, t0, t1, 2), h1));
  }
  return pieces;
}

// Collects an object's pieces with their part labels, named as CoACD names them.
class ObjectBuilder {
 public:
  ObjectBuilder(std::string code, std::string category, std::string display_name,
                std::vector<std::string> parts, double mass_kg, std::vector<MiniTask> tasks) {
    object_.code = std::move(code);
    object_.category = std::move(category);
    object_.display_name = std::move(display_name);
    object_.parts = std::move(parts);
    object_.mass_kg = mass_kg;
    object_.tasks = std::move(tasks);
  }

  ObjectBuilder& Add(const std::string& part, TriangleMesh piece) {
    piece.name = fmt::format("convex_{}", object_.pieces.size());
    object_.pieces.push_back(std::move(piece));
    object_.piece_labels.push_back(part);
    return *this;
  }

  ObjectBuilder& Add(const std::string& part, const std::vector<TriangleMesh>& pieces) {
    for (const TriangleMesh& piece : pieces) Add(part, piece);
    return *this;
  }

  // The pieces as modelled (a manipulation task's, in its table frame).
  MiniObject Modelled() { return std::move(object_); }

  // Moves the bounding-box centre to the origin: the pieces are modelled in
  // whatever frame is convenient (a mug's axis at x = y = 0, a tool from x = 0).
  MiniObject Build() {
    Eigen::AlignedBox3d box;
    for (const TriangleMesh& piece : object_.pieces) box.extend(piece.Bounds());
    const Vector3d centre = box.center();
    for (TriangleMesh& piece : object_.pieces) piece.vertices.colwise() -= centre;
    return std::move(object_);
  }

 private:
  MiniObject object_;
};

// Body: 8 cm across, 9.5 cm tall, a 6 mm floor and a 4.5 mm wall in 12 wedges.
// Handle: a D of 6 segments, 3 cm out from the wall, its ends sunk 3 mm into it.
MiniObject Mug() {
  constexpr double kROut = 0.04, kRIn = 0.0355, kHeight = 0.095, kFloor = 0.006;
  constexpr double kHandleX = kROut - 0.003, kHandleZ = 0.05, kHandleR = 0.025;
  constexpr double kHandleWidth = 0.009, kHandleThickness = 0.012;
  ObjectBuilder mug(
      "mini-mug", "mug", "Mug", {"body", "handle"}, 0.32,
      {{"drink", "Pick up the mug to drink from it.", "handle"},
       {"handover", "Hand the mug to someone so they can take it by the handle.", "body"}});
  mug.Add("body", Prism(kAlongZ, Circle(kROut, 24), 0, kFloor))
      .Add("body", Wall(12, kRIn, kROut, kFloor, kRIn, kROut, kHeight));
  // Segments in the xz plane (u = x, v = z), extruded across y.
  const Frame handle{{kHandleX, 0, kHandleZ}, Vector3d::UnitX(), Vector3d::UnitZ()};
  constexpr int kSegments = 6;
  for (int k = 0; k < kSegments; ++k) {
    const double t0 = -kPi / 2 + kPi * k / kSegments, t1 = -kPi / 2 + kPi * (k + 1) / kSegments;
    mug.Add("handle", Prism(handle,
                            AnnularSector(kHandleR - kHandleWidth / 2, kHandleR + kHandleWidth / 2,
                                          t0, t1, 1),
                            -kHandleThickness / 2, kHandleThickness / 2));
  }
  return mug.Build();
}

// 22 cm: a 10 cm oval handle and a 2 mm blade, 3 cm deep, curving up to the tip.
MiniObject Knife() {
  constexpr double kX0 = 0.098, kLength = 0.122, kFlat = 0.06, kSpine = 0.012, kEdge = -0.018;
  Polygon blade = {{kX0, kEdge}};
  constexpr int kArc = 8;  // a quarter ellipse from the end of the straight edge to the tip
  for (int k = 0; k <= kArc; ++k) {
    const double t = kPi / 2 * k / kArc;
    blade.emplace_back(kX0 + kFlat + (kLength - kFlat) * std::sin(t),
                       kSpine - (kSpine - kEdge) * std::cos(t));
  }
  blade.emplace_back(kX0, kSpine);
  return ObjectBuilder("mini-knife", "knife", "Kitchen knife", {"blade", "handle"}, 0.09,
                       {{"cut", "Hold the knife to cut the bread.", "handle"},
                        {"handover", "Pass the knife to someone handle first.", "blade"}})
      .Add("handle", Prism(kAlongX, Ellipse(0.012, 0.008, 16), 0, 0.10))
      .Add("blade", Prism(kAlongZ, blade, -0.001, 0.001))
      .Build();
}

// 30.5 cm: an oval handle and an 11 cm head across y (striking face on -y,
// claw tapering on +y).
MiniObject Hammer() {
  const Frame head{{0.29, 0, 0}, Vector3d::UnitZ(), Vector3d::UnitX()};  // extrudes along y
  return ObjectBuilder("mini-hammer", "hammer", "Claw hammer", {"head", "handle"}, 0.55,
                       {{"hammer", "Grip the hammer to drive in a nail.", "handle"},
                        {"handover", "Hand the hammer to someone handle first.", "head"}})
      .Add("handle", Prism(kAlongX, Ellipse(0.016, 0.0115, 16), 0, 0.28))
      .Add("head", Prism(kAlongX, Rect(0.03, 0.025), 0.275, 0.305))
      .Add("head", Prism(head, Circle(0.0125, 16), -0.05, -0.015))
      .Add("head", Loft(head, Rect(0.025, 0.03), 0.015, Rect(0.006, 0.02), 0.06))
      .Build();
}

// 30 cm: an oval grip, a tapering neck and an 8 cm x 10.5 cm blade with rounded
// front corners, 2 mm thick.
MiniObject Spatula() {
  constexpr double kLength = 0.105, kHalfWidth = 0.04, kCorner = 0.015;
  Polygon blade = {{0, -kHalfWidth}};
  constexpr int kArc = 4;
  for (int k = 0; k <= kArc; ++k) {  // front right corner, then front left
    const double t = kPi / 2 * k / kArc;
    blade.emplace_back(kLength - kCorner + kCorner * std::sin(t),
                       -kHalfWidth + kCorner - kCorner * std::cos(t));
  }
  for (int k = 0; k <= kArc; ++k) {
    const double t = kPi / 2 * k / kArc;
    blade.emplace_back(kLength - kCorner + kCorner * std::cos(t),
                       kHalfWidth - kCorner + kCorner * std::sin(t));
  }
  blade.emplace_back(0, kHalfWidth);
  return ObjectBuilder("mini-spatula", "spatula", "Spatula", {"blade", "handle"}, 0.07,
                       {{"flip", "Hold the spatula to flip a pancake.", "handle"}})
      .Add("handle", Prism(kAlongX, Ellipse(0.011, 0.006, 16), 0, 0.17))
      .Add("handle", Loft(kAlongX, Rect(0.014, 0.007), 0.165, Rect(0.03, 0.002), 0.20))
      .Add("blade", Prism(Shifted(kAlongZ, {0.195, 0, 0}), blade, -0.001, 0.001))
      .Build();
}

// 20 cm: a 2.8 cm round handle, 10.5 cm with its taper, and a 6 mm shaft
// ending in a flat 6 mm x 1 mm tip.
MiniObject Screwdriver() {
  return ObjectBuilder("mini-screwdriver", "screwdriver", "Screwdriver", {"shaft", "handle"}, 0.12,
                       {{"screw", "Hold the screwdriver to turn a screw.", "handle"}})
      .Add("handle", Prism(kAlongX, Circle(0.014, 16), 0, 0.09))
      .Add("handle", Loft(kAlongX, Circle(0.014, 16), 0.09, Circle(0.008, 16), 0.105))
      .Add("shaft", Prism(kAlongX, Circle(0.003, 16), 0.10, 0.19))
      .Add("shaft", Loft(kAlongX, Rect(0.004, 0.004), 0.188, Rect(0.006, 0.001), 0.20))
      .Build();
}

// 7 cm x 22 cm: body, shoulder and neck, with a cap overlapping the neck.
MiniObject Bottle() {
  return ObjectBuilder("mini-bottle", "bottle", "Bottle", {"body", "cap"}, 0.40,
                       {{"open", "Unscrew the cap of the bottle.", "cap"},
                        {"pour", "Pick up the bottle to pour from it.", "body"}})
      .Add("body", Prism(kAlongZ, Circle(0.035, 24), 0, 0.15))
      .Add("body", Loft(kAlongZ, Circle(0.035, 24), 0.15, Circle(0.014, 24), 0.185))
      .Add("body", Prism(kAlongZ, Circle(0.014, 24), 0.185, 0.20))
      .Add("cap", Prism(kAlongZ, Circle(0.016, 24), 0.198, 0.22))
      .Build();
}

// 24 cm across the rim, 4.5 cm deep, walls flaring out from a 21 cm floor in 16
// wedges; an 18 cm handle along +x near the rim, its neck sunk into the wall.
MiniObject Pan() {
  const Frame handle = Shifted(kAlongX, {0, 0, 0.036});
  return ObjectBuilder("mini-pan", "pan", "Frying pan", {"body", "handle"}, 0.95,
                       {{"saute", "Hold the pan by its handle to saute vegetables.", "handle"}})
      .Add("body", Prism(kAlongZ, Circle(0.105, 32), 0, 0.004))
      .Add("body", Wall(16, 0.101, 0.105, 0, 0.116, 0.12, 0.045))
      .Add("handle", Loft(handle, Rect(0.018, 0.012), 0.114, Rect(0.022, 0.012), 0.16))
      .Add("handle", Prism(handle, Ellipse(0.014, 0.008, 16), 0.155, 0.30))
      .Build();
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw InputError(fmt::format("{}: cannot write", path.string()));
}

void CreateFolders(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) {
    throw InputError(fmt::format("{}: cannot create folder: {}", path.string(), ec.message()));
  }
}

// Shifts a task modelled with the table at z = 0 so that the object's
// bounding-box centre is W's origin.
ManipulationTask Centred(ManipulationTask task) {
  Eigen::AlignedBox3d box;
  for (const TriangleMesh& piece : task.object.pieces) box.extend(piece.Bounds());
  const Vector3d centre = box.center();
  for (TriangleMesh& piece : task.object.pieces) piece.vertices.colwise() -= centre;
  for (TriangleMesh& piece : task.fixtures) piece.vertices.colwise() -= centre;
  task.support_z = -centre.z();
  if (task.goal_clear_z) *task.goal_clear_z -= centre.z();
  return task;
}

// A 24 x 12 x 10 cm box with a 10.4 x 2 cm slot in its top, and a 10 x 1.6 x
// 10 cm bundle of tissues half inside it on a vertical slide with 0.5 N of
// dry friction (the slot's grip). Pulled up 8 cm, its bottom is 3 cm clear
// of the box: out (the slide stands in for the slot's guidance).
ManipulationTask PullTissue() {
  constexpr double kBoxX = 0.24, kBoxY = 0.12, kBoxZ = 0.10, kWall = 0.005;
  constexpr double kSlotX = 0.104, kSlotY = 0.02;
  ManipulationTask task;
  task.object =
      ObjectBuilder("manip-tissue", "tissue", "Tissue", {"tissue"}, 0.02,
                    {{"pull_tissue", "Pull a tissue out of the box.", "tissue"}})
          .Add("tissue", Prism(Shifted(kAlongZ, {0, 0, kBoxZ - 0.05}), Rect(0.10, 0.016), 0, 0.10))
          .Modelled();
  const auto slab = [](double x0, double x1, double y0, double y1, double z0, double z1) {
    return Prism(Shifted(kAlongZ, {(x0 + x1) / 2, (y0 + y1) / 2, 0}), Rect(x1 - x0, y1 - y0), z0,
                 z1);
  };
  const double top = kBoxZ - kWall;
  task.fixtures = {
      slab(-kBoxX / 2, kBoxX / 2, -kBoxY / 2, -kSlotY / 2, top,
           kBoxZ),  // top, either side of the slot
      slab(-kBoxX / 2, kBoxX / 2, kSlotY / 2, kBoxY / 2, top, kBoxZ),
      slab(-kBoxX / 2, -kSlotX / 2, -kSlotY / 2, kSlotY / 2, top, kBoxZ),  // top, its ends
      slab(kSlotX / 2, kBoxX / 2, -kSlotY / 2, kSlotY / 2, top, kBoxZ),
      slab(-kBoxX / 2, kBoxX / 2, -kBoxY / 2, -kBoxY / 2 + kWall, 0, top),  // walls
      slab(-kBoxX / 2, kBoxX / 2, kBoxY / 2 - kWall, kBoxY / 2, 0, top),
      slab(-kBoxX / 2, -kBoxX / 2 + kWall, -kBoxY / 2 + kWall, kBoxY / 2 - kWall, 0, top),
      slab(kBoxX / 2 - kWall, kBoxX / 2, -kBoxY / 2 + kWall, kBoxY / 2 - kWall, 0, top)};
  task.slide = assets::SceneOptions::ObjectSlide{Vector3d::UnitZ(), 0.3, 0.5};
  task.motion_W = {{0, 0, 0.12}};
  task.goal_rise = 0.08;
  task.goal_text = "the tissue pulled up at least 8 cm (out of the box)";
  return Centred(std::move(task));
}

// A pot 20 cm across and 10 cm tall (a 5 mm wall in 16 wedges, a floor), its
// lid a 21 cm disc 1 cm thick with a knob 3 cm across and 3 cm tall. Lifted 6
// cm and moved 25 cm aside; the goal: the lid's centre 22 cm from the pot's
// axis (no overlap with the rim from above).
ManipulationTask OpenPot() {
  constexpr double kR = 0.10, kHeight = 0.10;
  ManipulationTask task;
  task.object = ObjectBuilder("manip-pot-lid", "pot lid", "Pot lid", {"lid", "knob"}, 0.30,
                              {{"open_pot", "Take the lid off the pot and set it aside.", "knob"}})
                    .Add("lid", Prism(kAlongZ, Circle(0.105, 32), kHeight, kHeight + 0.01))
                    .Add("knob", Prism(kAlongZ, Circle(0.015, 16), kHeight + 0.01, kHeight + 0.04))
                    .Modelled();
  task.fixtures = Wall(16, kR - 0.005, kR, 0.005, kR - 0.005, kR, kHeight);
  task.fixtures.push_back(Prism(kAlongZ, Circle(kR, 32), 0, 0.005));
  task.motion_W = {{0, 0, 0.06}, {0, 0.25, 0.06}};
  task.goal_aside = 0.22;
  task.goal_text = "the lid's centre at least 22 cm from the pot's axis (lifted off, set aside)";
  return Centred(std::move(task));
}

// A vase 8 cm across and 20 cm tall (a 1 cm wall in 12 wedges, a 1 cm floor)
// holding a flower: an 8 mm stem 29 cm long (labelled "stem" where it stands
// above the rim) under a blossom 6 cm across. Lifted 25 cm; the goal: every
// point of the flower 1 cm above the rim.
ManipulationTask TakeFlower() {
  constexpr double kRim = 0.20, kFloor = 0.01;
  ManipulationTask task;
  task.object = ObjectBuilder("manip-flower", "flower", "Flower", {"stem", "blossom"}, 0.03,
                              {{"take_flower", "Take the flower out of the vase.", "stem"}})
                    .Add("stem", Prism(kAlongZ, Circle(0.004, 12), kFloor, kRim))
                    .Add("stem", Prism(kAlongZ, Circle(0.004, 12), kRim, kFloor + 0.29))
                    .Add("blossom", Loft(kAlongZ, Circle(0.012, 12), kFloor + 0.29,
                                         Circle(0.03, 12), kFloor + 0.33))
                    .Modelled();
  task.fixtures = Wall(12, 0.03, 0.04, kFloor, 0.03, 0.04, kRim);
  task.fixtures.push_back(Prism(kAlongZ, Circle(0.04, 24), 0, kFloor));
  task.motion_W = {{0, 0, 0.25}};
  task.goal_clear_z = kRim + 0.01;
  task.goal_text = "every point of the flower at least 1 cm above the vase's rim";
  return Centred(std::move(task));
}

// The mini suite's bottle on the table; lifted 12 cm; the goal: 8 cm up and
// still in the hand.
ManipulationTask PickUpBottle() {
  ManipulationTask task;
  task.object = Bottle();
  task.object.code = "manip-bottle";
  task.object.tasks = {{"pick_up_bottle", "Pick up the bottle.", "body"}};
  Eigen::AlignedBox3d box;
  for (const TriangleMesh& piece : task.object.pieces) box.extend(piece.Bounds());
  for (TriangleMesh& piece : task.object.pieces) piece.vertices.row(2).array() -= box.min().z();
  task.motion_W = {{0, 0, 0.12}};
  task.goal_rise = 0.08;
  task.goal_held = true;
  task.goal_text = "the bottle lifted at least 8 cm and still in the hand";
  return Centred(std::move(task));
}

}  // namespace

std::vector<ManipulationTask> BuildManipulationTasks() {
  return {PullTissue(), OpenPot(), TakeFlower(), PickUpBottle()};
}

std::vector<MiniObject> BuildMiniObjects() {
  return {Mug(), Knife(), Hammer(), Spatula(), Screwdriver(), Bottle(), Pan()};
}

void WriteMiniSuite(const std::filesystem::path& root) {
  using nlohmann::ordered_json;
  ordered_json objects = ordered_json::array();
  for (const MiniObject& object : BuildMiniObjects()) {
    const std::filesystem::path folder = root / "meshdata" / object.code / "coacd";
    CreateFolders(folder);
    assets::WriteObjGroups(folder / "decomposed.obj", object.pieces);
    const ordered_json parts = {
        {"schema", 1}, {"per", "piece"}, {"labels", object.piece_labels}, {"parts", object.parts}};
    WriteText(folder / "parts.json", parts.dump(2) + "\n");

    ordered_json tasks = ordered_json::array();
    for (const MiniTask& task : object.tasks) {
      tasks.push_back(
          {{"task", task.task}, {"instruction", task.instruction}, {"part", task.part}});
    }
    objects.push_back({{"code", object.code},
                       {"category", object.category},
                       {"display_name", object.display_name},
                       {"parts", object.parts},
                       {"mass_kg", object.mass_kg},
                       {"tasks", tasks}});
  }
  WriteText(root / "mini_suite.json",
            ordered_json({{"schema", 1}, {"objects", objects}}).dump(2) + "\n");
}

}  // namespace gd::benchmarks
