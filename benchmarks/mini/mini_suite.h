#pragma once

#include <Eigen/Geometry>  // TriangleMesh::Bounds() returns an AlignedBox3d
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/object_task.h"
#include "assets/scene.h"

namespace gd::benchmarks {

// One task of an object (the mini suite's tasks are written in this form).
using MiniTask = assets::ObjectTask;

// An everyday object of the embedded mini suite, made of convex pieces.
//
// Frame: origin at the centre of the object's axis-aligned bounding box (as
// DexGraspNet normalises), z up as the object rests on a table: a mug, bottle
// or pan stands upright; a long tool lies along x with its thin axis along z.
// Units: metres, real sizes (no DexGraspNet scale factor applies).
struct MiniObject {
  std::string code;                // "mini-mug": the folder name under meshdata/
  std::string category;            // "mug"
  std::string display_name;        // "Mug"
  std::vector<std::string> parts;  // functional parts, e.g. {"body", "handle"}
  double mass_kg = 0;
  std::vector<MiniTask> tasks;
  // Closed, outward-wound convex polyhedra named "convex_<i>", in file order,
  // standing in for CoACD's pieces: MuJoCo collides with each piece's hull, so
  // hollow shapes (a mug's body) are rings of pieces, never one solid.
  std::vector<assets::TriangleMesh> pieces;
  std::vector<std::string> piece_labels;  // the part of each piece, one per piece
};

// Mug, knife, hammer, spatula, screwdriver, bottle and pan, always the same
// (bit-identical geometry); no I/O.
std::vector<MiniObject> BuildMiniObjects();

// A post-grasp manipulation task (the seed paper's Table IV and its
// policy-learning tasks): a movable object, the static fixture it sits in or
// on, a table, and a goal on the object's state at the end.
//
// Frame W: the object rests at the identity (its bounding-box centre at the
// origin, as MiniObject's), z up; the table is the plane z = support_z.
// Units: metres, kilograms, newtons.
struct ManipulationTask {
  MiniObject object;                           // its one task names the part the hand grasps
  std::vector<assets::TriangleMesh> fixtures;  // static convex pieces, in W
  double support_z = 0;
  // Where the object is not free (a tissue in its box's slot).
  std::optional<assets::SceneOptions::ObjectSlide> slide;
  // The task's motion of the object after the grasp, as a person would do
  // it: displacements of its origin in W, reached in order (ground truth:
  // only the synthetic demonstrator reads it).
  std::vector<Eigen::Vector3d> motion_W;
  // The goal; every term that is set must hold at the end.
  double goal_rise = 0;                // m: the origin rose at least this along +z
  double goal_aside = 0;               // m: the origin moved at least this horizontally
  std::optional<double> goal_clear_z;  // m: every vertex of the object above this z
  bool goal_held = false;              // the hand still touches the object
  std::string goal_text;               // the goal in words
};

// Pull a tissue from its box, open a pot (lift its lid off and set it aside),
// take a flower from a vase, pick up a bottle; always the same; no I/O.
std::vector<ManipulationTask> BuildManipulationTasks();

// Writes the objects in DexGraspNet's layout, so its reader serves both:
//   <root>/meshdata/<code>/coacd/decomposed.obj  one `o convex_<i>` group per piece
//   <root>/meshdata/<code>/coacd/parts.json      {"schema": 1, "per": "piece",
//                                                 "labels": [...], "parts": [...]}
//   <root>/mini_suite.json                       {"schema": 1, "objects": [{code,
//                                                 category, display_name, parts,
//                                                 mass_kg, tasks: [{task,
//                                                 instruction, part}]}]}
// Creates folders as needed and overwrites earlier output with identical bytes.
// Throws gd::InputError naming the path that cannot be written.
void WriteMiniSuite(const std::filesystem::path& root);

}  // namespace gd::benchmarks
