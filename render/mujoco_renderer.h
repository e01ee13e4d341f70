#pragma once

// MuJoCo off-screen rendering (mjr) through EGL: RGB, metric depth and a
// hand / object / task-part segmentation from pinhole cameras at any pose.
//
// Threads: one EGL context per worker thread (ThreadEglContext, a
// thread_local that stays current on its thread), not a render queue. A GL
// context can be current on one thread only, and trials already run one per
// worker thread with their own mjData, so a per-thread context renders where
// the trial's data lives, with no hand-off, no copy of mjData and no lock on
// the frame path; a queue would serialise all rendering on one thread, which
// on llvmpipe (itself multi-threaded) gains nothing and on a GPU loses the
// overlap. The one shared state is MuJoCo's glad loader, whose GL entry points
// are process globals that mjr_makeContext rewrites: making and freeing mjr
// contexts is serialised by a mutex, rendering is not.

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "assets/demo_bundle.h"
#include "assets/scene.h"
#include "render/egl_context.h"
#include "render/raycast.h"

namespace gd::render {

// Labels in RaycastImage::label of a rendered view; -1 is the background.
enum SegmentLabel : int {
  kLabelOther = 0,  // geoms in no class below (the world, decorations)
  kLabelHand = 1,
  kLabelObject = 2,
  kLabelTaskPart = 3,  // object geoms in the task part
};

// A pinhole camera at X_WC, OpenCV convention (x right, y down, z forward),
// with square pixels (fx == fy: MuJoCo derives the horizontal field of view
// from the vertical one and the aspect ratio); cx, cy as in RaycastScene
// (the pixel u spans [u, u + 1]).
struct RigCamera {
  std::string name;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  assets::CameraIntrinsics intrinsics;
};

// Intrinsics of a centred camera with a vertical field of view (degrees).
assets::CameraIntrinsics CenteredIntrinsics(int width, int height, double fovy_deg);

// Cameras on a sphere around `center_W`, each looking at it, far enough that
// a ball of radius `radius_m` × `margin` fills the smaller field of view.
// Known names, by where the camera sits (world = object frame at rest):
// front +X, back −X, left +Y, right −Y (image up +Z for these), top +Z
// (image up −X, so the front is at the bottom), iso (+1, +1, +1)/√3.
// Throws RenderError for another name.
std::vector<RigCamera> OrbitRig(const Eigen::Vector3d& center_W, double radius_m,
                                const std::vector<std::string>& names,
                                const assets::CameraIntrinsics& intrinsics, double margin = 1.6);

// The segmentation class of every model geom (kLabel*): hand geoms are those
// on bodies below `hand_root_body`, object geoms those of `object_body`,
// of which `part_geoms` are the task part.
std::vector<int> GeomLabels(const mjModel* m, int hand_root_body, int object_body,
                            const std::vector<int>& part_geoms = {});
std::vector<int> GeomLabels(const assets::CompiledScene& scene,
                            const std::vector<int>& part_geoms = {});

// The centre (world frame, m) and radius (m) of a ball around `geoms` at
// `d`'s poses (geom_xpos ± geom_rbound: conservative).
std::pair<Eigen::Vector3d, double> BoundingBall(const mjModel* m, const mjData* d,
                                                const std::vector<int>& geoms);

// Geom groups to draw: 0–2 (MuJoCo's default; the scene's hands keep visual
// meshes in group 1, collision geoms in 3, the object in 0), plus the groups
// of the geoms of every hand body that has none in 0–2 (DexGraspNet's Shadow
// MJCF draws its links only as collision capsules, in group 4).
std::array<bool, mjNGROUP> VisibleGroups(const mjModel* m, const std::vector<int>& geom_labels);

struct MujocoRenderOptions {
  int width = 640, height = 480;  // pixels; the off-screen buffer is sized to fit
  int samples = 4;                // MSAA samples for RGB (segmentation is drawn without)
  bool shadows = false;           // about 3× slower on llvmpipe (shared/reference/build.md)
  bool reflections = false;
  // Geom groups drawn. The scene's hands put visual meshes in group 1 and
  // collision geoms in group 3 (assets/hand_model.cc); the object is group 0.
  std::array<bool, mjNGROUP> geom_groups{true, true, true, false, false, false};
  bool segmentation = true;  // a second pass; off halves the cost of a view
  bool opaque = true;        // alpha 1 for every geom: collision geoms are often translucent
};

// Per-label colour overrides (RGB in [0, 1]) for figures: a hand drawn in a
// tint instead of its materials.
struct Tint {
  int label = kLabelHand;
  Eigen::Vector3d rgb{0.2, 0.4, 0.9};
};

// What a figure or survey view draws beyond the model (never an
// observation): a light background, a ground slab lit from within (a
// headlight grazes a floor and leaves it dark), a colour per geom, geoms
// left out.
struct FigureDecor {
  Eigen::Vector3d background_rgb{0.96, 0.96, 0.95};  // where nothing is drawn
  std::optional<double> ground_z;                    // the slab's top (m, world z); none: no slab
  Eigen::Vector3d ground_center_W = Eigen::Vector3d::Zero();  // its x, y (m)
  double ground_half_extent_m = 1;
  Eigen::Vector3d ground_rgb{0.80, 0.80, 0.78};
  std::map<int, Eigen::Vector3d> geom_rgb;  // model geom id -> RGB in [0, 1]
  std::vector<int> hidden_geoms;            // model geom ids not drawn
};

// An mjr context for one model, in this thread's EGL context. Use it on the
// thread that made it only (checked). Throws RenderError when EGL or the
// off-screen buffer cannot be set up, and assets::MujocoError for MuJoCo's own
// errors (with InstallMujocoHandlers).
class MujocoRenderer {
 public:
  MujocoRenderer(const mjModel* m, const MujocoRenderOptions& options);
  ~MujocoRenderer();
  MujocoRenderer(const MujocoRenderer&) = delete;
  MujocoRenderer& operator=(const MujocoRenderer&) = delete;

  // The view at `d`'s poses (kinematics must be current: mj_kinematics or
  // mj_forward). Depth in metres along the camera's +z, 0 where nothing is
  // drawn; rows top first. `geom_labels` (GeomLabels) fills `label`, else all
  // -1. `camera.intrinsics` must match the options' size. `decor` (figures
  // only) adds to the view; its slab is in depth, labelled "other".
  RaycastImage Render(mjData* d, const RigCamera& camera, const std::vector<int>* geom_labels,
                      const std::vector<Tint>& tints = {}, const FigureDecor* decor = nullptr);

  const MujocoRenderOptions& options() const { return options_; }
  // The EGL platform and GL renderer in use, for run provenance.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  MujocoRenderOptions options_;
};

// Metric depth (m) from a [0, 1] OpenGL depth value under a perspective
// frustum [near, far] (m); 0 for the far plane (nothing drawn).
double MetricDepth(float d, double near_m, double far_m);

}  // namespace gd::render
