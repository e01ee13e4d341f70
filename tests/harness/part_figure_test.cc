// The annotation review figure: parts in their legend colours, tasks listed.

#include "harness/part_figure.h"

#include <gtest/gtest.h>

#include <map>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;

// Shading scales a flat colour; its direction (r : g : b) names the part.
std::string PartOf(const uint8_t* rgb, const gd::harness::PartFigure& figure) {
  const Eigen::Vector3d c(rgb[0], rgb[1], rgb[2]);
  if (c.minCoeff() > 250) return "";  // the background
  std::string best;
  double best_cos = 0.999;
  for (const auto& [part, colour] : figure.legend) {
    const Eigen::Vector3d p(colour[0], colour[1], colour[2]);
    const double cos = c.normalized().dot(p.normalized());
    if (cos > best_cos) best_cos = cos, best = part;
  }
  return best;
}

// The DexGraspNet mug with the repository's annotations: the handle is
// drawn in its own colour, smaller than the body, and the tasks are listed.
TEST(PartFigureTest, DrawsEachPartInItsLegendColour) {
  GD_REQUIRE_SHARED_DATA();
  const gd::assets::DexGraspNetDataset dataset(
      gd::testing::SharedDataDir() / "dexgraspnet_sample",
      fs::path(GD_SOURCE_DIR) / "benchmarks/annotations/dexgraspnet_sample");
  const gd::assets::DexGraspNetObject mug =
      dataset.LoadObject("core-mug-8570d9a8d24cb0acbebd3c0c0c70fb03");
  gd::harness::PartFigureOptions options;
  options.view_px = 200;
  const gd::harness::PartFigure figure = gd::harness::RenderPartFigure(mug, options);
  ASSERT_EQ(figure.legend.size(), 2u);
  EXPECT_EQ(figure.legend[0].first, "body");
  EXPECT_EQ(figure.legend[1].first, "handle");
  EXPECT_EQ(figure.image.width, 600);
  // Per view: pixels of each part.
  for (int v = 0; v < 3; ++v) {
    std::map<std::string, int> count;
    for (int y = 0; y < 200; ++y)
      for (int x = 200 * v; x < 200 * (v + 1); ++x)
        ++count[PartOf(&figure.image.rgb[3 * (static_cast<size_t>(y) * figure.image.width + x)],
                       figure)];
    EXPECT_GT(count["handle"], 100) << "view " << v;
    EXPECT_GT(count["body"], 3 * count["handle"]) << "view " << v;
  }
  // Below the views: the legend and the two tasks, one line each.
  EXPECT_GE(figure.image.height, 200 + 4 * 22);

  gd::assets::DexGraspNetObject bare = mug;
  bare.piece_labels.clear();
  bare.face_labels.clear();
  EXPECT_THROW(gd::harness::RenderPartFigure(bare), gd::InputError);
}

}  // namespace
