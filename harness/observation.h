#pragma once

// The observation each trial's method sees (assets/observation.h): the
// object in its scene, rendered from the suite's camera with the suite's
// depth noise, the mask drawn by the named perception.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "assets/mesh.h"
#include "assets/observation.h"
#include "harness/provider.h"
#include "render/depth_noise.h"

namespace YAML {
class Emitter;
class Node;
}  // namespace YAML

namespace gd::harness {

// Where a camera stands: it looks at the centre of the object's bounding
// box from `distance`, from the direction of azimuth (about +z of W, from +x)
// and elevation (above the xy plane), image up along +z.
struct ViewPose {
  double distance = 0.6;  // m
  double azimuth_deg = -50, elevation_deg = 30;
};

// Suite keys under `observation:`: width, height, focal, distance,
// azimuth_deg, elevation_deg (the primary view), more_views (a list of
// {distance, azimuth_deg, elevation_deg}, each defaulting to the primary's),
// noise, perception, segmenter, capture.
struct ObservationOptions {
  int width = 320, height = 240;  // px, every view
  double focal = 320;             // px, fx = fy; principal point at the image centre
  ViewPose view;                  // the primary view
  std::vector<ViewPose> more_views;
  render::DepthNoiseOptions noise;  // every view, each with its own draw
  // Who draws the object mask: "oracle" (the renderer's labels, or a
  // capture's mask.png: tables name it) or "provider" (`segmenter`).
  std::string perception = "oracle";
  // The segmenter of `perception: provider`, run once per view. Its request:
  // {"observation": folder (a capture folder of this one view,
  // assets/observation.h, its mask.png all zero), "object": the object's
  // category, e.g. "mug"}; it writes {out}/mask.png, 8-bit grey of the
  // view's size, nonzero on the object.
  std::optional<ProviderSpec> segmenter;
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
Eigen::Isometry3d ObservationCamera_WC(const ViewPose& view,
                                       const std::vector<assets::TriangleMesh>& pieces_W);

// The views of `pieces_W` on the table z = support_z (none: floating), among
// the static `fixtures_W` (a vase: seen, outside the object mask),
// ray-cast, with noise drawn from `seed` (and the view's index); the object
// mask from the labels.
assets::Observation RenderObservation(const ObservationOptions& options,
                                      const std::vector<assets::TriangleMesh>& pieces_W,
                                      std::optional<double> support_z, uint64_t seed,
                                      const std::vector<assets::TriangleMesh>& fixtures_W = {});

// `observation` written once as a capture folder under
// <cache_dir>/observations/<hash of its contents>/, for providers that are
// given it (a segmenter, a video generator, a part segmenter): the same
// observation always gives the same folder, so providers' caches hold.
std::filesystem::path StoreObservation(const assets::Observation& observation,
                                       const std::filesystem::path& cache_dir);

// Asks `provider` for one mask per view: `request` with "observation" set to
// the view's StoreObservation folder; its answer is {out}/<file>, 8-bit grey
// of the view's size (ReadMaskPng). Throws ProviderFailure "<what> '<name>'
// on view <i>: <reason>[; stderr: ...]".
std::vector<std::vector<uint8_t>> AskMaskPerView(const ProviderSpec& provider,
                                                 const std::string& what,
                                                 const std::vector<assets::Observation>& views,
                                                 const nlohmann::json& request,
                                                 const std::string& file,
                                                 const std::filesystem::path& cache_dir);

// Replaces every view's mask by the segmenter's answer (perception
// "provider:<name>"). Throws ProviderFailure when it fails or writes no
// usable mask.
void SegmentObservation(const ProviderSpec& segmenter, const std::string& object_category,
                        const std::filesystem::path& cache_dir, assets::Observation& observation);

}  // namespace gd::harness
