#pragma once

// A figure to review an object's part and task annotations on: the object
// from several sides, each piece (or face) coloured by its part, with a
// legend of the parts and the tasks that name them.

#include <string>
#include <vector>

#include "assets/dexgraspnet.h"
#include "render/raycast.h"

namespace gd::harness {

struct PartFigureOptions {
  int view_px = 320;  // each view is view_px × view_px
  double elevation_deg = 30;
  std::vector<double> azimuths_deg = {-50, 70, 190};
};

struct PartFigure {
  render::RaycastImage image;  // rgb only: the views side by side, the legend below
  // The colour each part was drawn in, 0-255 (unlabelled pieces: grey).
  std::vector<std::pair<std::string, std::array<uint8_t, 3>>> legend;
};

// Throws gd::InputError when the object has no part labels.
PartFigure RenderPartFigure(const assets::DexGraspNetObject& object,
                            const PartFigureOptions& options = {});

}  // namespace gd::harness
