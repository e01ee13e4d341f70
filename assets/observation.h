#pragma once

// What the robot's cameras see of a trial before it acts: RGB-D views of the
// object in its scene, from cameras with known intrinsics and poses.
//
// Frames: C is the camera (OpenCV: x right, y down, z forward), W the
// benchmark's world; X_WC is the robot's camera calibration, which a real
// robot knows. Units: metres; images row-major from the top-left pixel.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "assets/demo_bundle.h"

namespace gd::assets {

struct Observation {
  CameraIntrinsics camera;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  std::vector<float> depth;          // m along +z of C, 0 where the sensor gave none
  std::vector<uint8_t> rgb;          // 3 per pixel, or empty
  std::vector<uint8_t> object_mask;  // nonzero on the object (the perception's answer)
  // Where the images came from ("rendered", "capture:<dir>") and who drew the
  // mask ("oracle": the renderer's labels; "provider:<name>": a segmenter).
  // Tables name an oracle's variant.
  std::string source, perception;
  // Further views of the same scene, each with its own camera and X_WC (their
  // own other_views empty). This one is the primary view: the one a video
  // generator is conditioned on and the demonstration is registered to.
  std::vector<Observation> other_views;

  float DepthAt(int u, int v) const { return depth[static_cast<size_t>(v) * camera.width + u]; }
  bool MaskAt(int u, int v) const {
    return object_mask[static_cast<size_t>(v) * camera.width + u] != 0;
  }

  // The masked depth back-projected, in C (m); every `stride`-th pixel in x and y.
  std::vector<Eigen::Vector3d> ObjectCloud_C(int stride = 1) const;

  // This view and the others, primary first.
  std::vector<const Observation*> Views() const;
};

// A real capture in place of the rendered view, one folder per object:
//
//   observation.json  {"schema": 1, "width": W, "height": H, "fx": .., "fy": ..,
//                      "cx": .., "cy": .., "X_WC": [16 numbers, row-major],
//                      "perception": "<what drew mask.png>"}
//   depth.png         16-bit, millimetres, 0 = no depth
//   mask.png          8-bit, nonzero on the object
//   rgb.png           optional, 8-bit colour
//   views/<name>/     optional: further views, each a folder like this one
//                     (without views/ of its own), read in name order
//
// Throws gd::InputError naming the file and key (or the image and what its
// size or type should be).
Observation ReadObservationCapture(const std::filesystem::path& dir);

// Writes `observation` as a capture folder that ReadObservationCapture reads
// back (depth to the millimetre; views/01, views/02, ... for the others),
// for providers that are given the observation and for users who keep it.
// Throws gd::InputError naming the path that cannot be written.
void WriteObservationCapture(const std::filesystem::path& dir, const Observation& observation);

// An 8-bit grey PNG of `width` × `height` (a provider's mask) as 0/1 per
// pixel. Throws gd::InputError naming the file and what it should be.
std::vector<uint8_t> ReadMaskPng(const std::filesystem::path& path, int width, int height);

}  // namespace gd::assets
