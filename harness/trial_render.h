#pragma once

// Views of a finished trial for survey sheets and figures (the design's
// "render" stage): the glue between the runner and render/. Kept out of
// runner.cc so that the runner calls one function after a trial.

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "assets/scene.h"

namespace YAML {
class Node;
class Emitter;
}  // namespace YAML

namespace gd::harness {

// The suite's `render:` block.
struct RenderSpec {
  bool enabled = false;
  int width = 640, height = 480;  // pixels
  double fovy_deg = 45;           // vertical field of view
  // render::OrbitRig names: front, back, left, right, top, iso.
  std::vector<std::string> cameras{"front", "left", "top"};
  double margin = 1.6;  // the object's bounding ball × margin fills the view
  // "grasp": the method's grasp as placed, before any simulation (what a
  // survey rates: a dropped object would leave the hand out of view);
  // "final": the state the protocol's simulation ended in.
  std::string state = "grasp";
  bool depth = false;   // also <camera>_depth.png: 16-bit millimetres, 0 = nothing
  bool labels = false;  // also <camera>_label.png: 0 background, 1 other, 2 hand, 3 object, 4 part
  // also <video_camera>/frame_NNNN.png and animation.png (APNG) of the
  // protocol's simulation, one frame every 1 / video_fps simulated seconds.
  bool video = false;
  std::string video_camera = "iso";
  double video_fps = 25;
};

// From YAML (`where` is its key path, for messages); throws gd::InputError
// for unknown keys, wrong types and out-of-range values.
RenderSpec ParseRenderSpec(const YAML::Node& node, const std::string& source,
                           const std::string& where);
// The block as config.resolved.yaml shows it (a map value).
void EmitRenderSpec(YAML::Emitter& out, const RenderSpec& spec);

// The object geoms (SceneLayout::object_geoms) whose piece is labelled
// `part`; empty when there are no labels or no part.
std::vector<int> TaskPartGeoms(const assets::CompiledScene& scene,
                               const std::vector<std::string>& piece_labels,
                               const std::string& part);

// Records the simulation's states for a video: pass OnStep() as the
// protocol's step observer, then the recorder to RenderTrialViews.
class SimulationRecorder {
 public:
  SimulationRecorder(const mjModel* m, double frames_per_second);
  void OnStep(const mjData& d);
  const std::vector<std::vector<double>>& frames() const { return qpos_; }

 private:
  int nq_;
  double period_;
  double next_time_ = 0;
  double last_time_ = -1;
  std::vector<std::vector<double>> qpos_;  // per frame
};

struct TrialRenderInput {
  std::shared_ptr<const assets::CompiledScene> scene;
  const mjData* final_state = nullptr;        // qpos (and mocap) at the end of the trial
  std::optional<assets::HandState> grasp;     // for state: grasp
  std::vector<int> part_geoms;                // TaskPartGeoms
  const SimulationRecorder* video = nullptr;  // for video: true
  std::string trial_id;
  std::filesystem::path out;  // the run's folder: views go to out/renders/<trial_id>/
  // Grasps to show beside `grasp` (TaskGrasp: its top matched candidates):
  // non-empty, each camera also gets <camera>_matches.png, the object with
  // `grasp` in blue and these in green, brown and red (TaskGraspFigureTints).
  std::vector<assets::HandState> matches;
  // One per object piece (SceneLayout::object_geoms order): each part in
  // its own colour (render::PartColour, parts in name order).
  std::vector<std::string> piece_labels;
  // A scan of the object (TaskGrasp's), world frame, with a colour per point:
  // drawn as points in the matches figure (in place of the object's mesh)
  // and in every view of a scene without the object.
  const Eigen::Matrix3Xd* cloud_W = nullptr;
  const Eigen::Matrix3Xd* cloud_rgb = nullptr;
  // False when the scene's object is CompileHandOnlyScene's stand-in: it is
  // not drawn, and the views frame the cloud.
  bool scene_has_object = true;
};

// Renders `spec.cameras` views into out/renders/<trial_id>/<camera>.png (and
// the optional depth, labels and video). The views are for raters and
// figures: a light background, a ground slab under the object at rest, its
// parts coloured, red dots where the hand touches the object; the depth and
// label images are of the scene alone. Never throws: a failure (no EGL, an
// unwritable folder) is a warning in details["render"]["warning"], beside the
// files written, the platform and the seconds taken. The renderer is per
// thread and kept while trials reuse its scene.
void RenderTrialViews(const RenderSpec& spec, const TrialRenderInput& input,
                      nlohmann::ordered_json& details);

// The seed paper's "same task across hands" figures from a run's renders:
// for every (benchmark, split, method, variant, demos, object, task) with
// views of `camera` for at least one hand, those views side by side, each
// captioned with the hand and the trial's outcome, written to
// DIR/renders/figures/<object>_<task>_<method>_<variant>_<demos>.png.
// Returns the files written. Throws gd::InputError when DIR is not a run or
// none of its trials has such a view.
std::vector<std::filesystem::path> WriteAcrossHandsFigures(const std::filesystem::path& dir,
                                                           const std::string& camera);

}  // namespace gd::harness
