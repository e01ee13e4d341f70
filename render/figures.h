#pragma once

// Figures from rendered views: several grasps of one object in one image,
// labelled grids, and short animations. Images are RaycastImage (RGB rows
// top first; depth in m and labels where a function says so).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "assets/scene.h"
#include "render/mujoco_renderer.h"
#include "render/raycast.h"

namespace gd::render {

// Distinct tints for up to 8 hands (RGB in [0, 1]), then repeating.
Eigen::Vector3d FigureTint(int index);

// The colour of the index-th part of an object (its parts in name order),
// colour-blind-safe hues then repeating; kUnlabelledRgb for no part. The part
// figures (`assets render-parts`) and trial views share them.
Eigen::Vector3d PartColour(int index);
inline const Eigen::Vector3d kUnlabelledRgb{150 / 255.0, 150 / 255.0, 150 / 255.0};

// TaskGrasp's figure (the seed paper's): the grasp in blue, its top-3
// matched candidates in green, brown and red.
std::vector<Eigen::Vector3d> TaskGraspFigureTints();

// Points (world frame, m) drawn into `image` as discs of `radius_px`, each
// in its colour (RGB in [0, 1], one column per point), far to near; a disc
// pixel is hidden where the image's depth is nearer (by 2 mm), and drawn
// pixels take the point's depth. Points behind the camera are skipped.
void DrawPoints(RaycastImage& image, const RigCamera& camera, const Eigen::Matrix3Xd& points_W,
                const Eigen::Matrix3Xd& rgb, int radius_px);

// Markers over everything (contacts, which lie inside the surfaces that
// touch): a filled disc of `radius_px` in `rgb` ringed in white, at each
// point (world frame) in front of the camera.
void DrawMarkers(RaycastImage& image, const RigCamera& camera,
                 const std::vector<Eigen::Vector3d>& points_W, const Eigen::Vector3d& rgb,
                 int radius_px);

// Z-buffer composition of views of the same scene: each pixel from the layer
// nearest the camera (depth > 0), ties to the earlier layer; the background
// where no layer has depth. All layers must have the same size with depth.
RaycastImage ComposeByDepth(const std::vector<RaycastImage>& layers);

// One object with several hand configurations, each hand tinted in its own
// colour (FigureTint(i) unless `tints` gives them): each grasp is rendered
// separately with the object at the identity (SetHandState), then composed
// by depth, so hands occlude each other and the object correctly. `d` is
// scratch data for `scene` (its state is overwritten); `decor` is drawn in
// every layer.
RaycastImage RenderGraspsFigure(MujocoRenderer& renderer, const assets::CompiledScene& scene,
                                const std::vector<assets::HandState>& grasps,
                                const RigCamera& camera, mjData* d,
                                std::vector<Eigen::Vector3d> tints = {},
                                const FigureDecor* decor = nullptr);

// Tiles in a grid of `columns`, row by row, each with its caption in a band
// above it (OpenCV's Hershey font). Tiles may differ in size: cells take the
// largest. The result has RGB only.
RaycastImage ComposeGrid(const std::vector<RaycastImage>& tiles,
                         const std::vector<std::string>& captions, int columns);

// A short animation: `frames` as dir/frame_0000.png, ... and the same frames
// as one animated PNG, dir/animation.png (APNG: plays in browsers, a plain
// PNG viewer shows the first frame). All frames the same size. Throws
// gd::InputError naming the path when a file cannot be written.
void WriteAnimation(const std::filesystem::path& dir, const std::vector<RaycastImage>& frames,
                    double frames_per_second);

}  // namespace gd::render
