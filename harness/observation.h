#pragma once

// The observation each trial's method sees (assets/observation.h): the
// object in its scene, rendered from the suite's camera with the suite's
// depth noise, the mask drawn by the named perception.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/observation.h"
#include "render/depth_noise.h"

namespace YAML {
class Emitter;
class Node;
}  // namespace YAML

namespace gd::harness {

// Suite keys under `observation:`. The camera looks at the centre of the
// object's bounding box from `distance`, from the direction of azimuth (about
// +z of W, from +x) and elevation (above the xy plane), image up along +z.
struct ObservationOptions {
  int width = 320, height = 240;  // px
  double focal = 320;             // px, fx = fy; principal point at the image centre
  double distance = 0.6;          // m
  double azimuth_deg = -50, elevation_deg = 30;
  render::DepthNoiseOptions noise;
  // Who draws the object mask: "oracle" (the renderer's labels; the only one
  // so far: tables name it).
  std::string perception = "oracle";
  // A folder of real captures, <capture>/<object code>/ (assets/observation.h),
  // used instead of rendering; empty: render.
  std::filesystem::path capture;
};

// Relative `capture` folders are relative to `base_dir` (the suite file's).
ObservationOptions ParseObservationOptions(const YAML::Node& node, const std::string& source,
                                           const std::string& where,
                                           const std::filesystem::path& base_dir);
void EmitObservationOptions(YAML::Emitter& out, const ObservationOptions& options);

// The camera's pose for an object whose pieces (W) are `pieces_W`.
Eigen::Isometry3d ObservationCamera_WC(const ObservationOptions& options,
                                       const std::vector<assets::TriangleMesh>& pieces_W);

// The view of `pieces_W` on the table z = support_z (none: floating),
// ray-cast, with noise drawn from `seed`; the object mask from the labels.
assets::Observation RenderObservation(const ObservationOptions& options,
                                      const std::vector<assets::TriangleMesh>& pieces_W,
                                      std::optional<double> support_z, uint64_t seed);

}  // namespace gd::harness
