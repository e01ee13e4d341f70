#include "results/agreement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace {

using gd::results::AlphaMetric;
using gd::results::KrippendorffAlpha;

// Krippendorff (2011), "Computing Krippendorff's Alpha-Reliability", section
// C: 4 observers × 12 units, values 1-5, with missing data (0 here). Unit 12
// has one value only and is not pairable. Published: nominal 0.743, ordinal
// 0.815, interval 0.849 (n.. = 40 pairable values).
std::vector<std::vector<double>> TextbookUnits() {
  const int kData[4][12] = {
      {1, 2, 3, 3, 2, 1, 4, 1, 2, 0, 0, 0},  // A
      {1, 2, 3, 3, 2, 2, 4, 1, 2, 5, 0, 3},  // B
      {0, 3, 3, 3, 2, 3, 4, 2, 2, 5, 1, 0},  // C
      {1, 2, 3, 3, 2, 4, 4, 1, 2, 5, 1, 0},  // D
  };
  std::vector<std::vector<double>> units(12);
  for (const auto& coder : kData) {
    for (int u = 0; u < 12; ++u) {
      if (coder[u] != 0) units[u].push_back(coder[u]);
    }
  }
  return units;
}

TEST(KrippendorffAlpha, MatchesTheTextbookExample) {
  const auto units = TextbookUnits();
  const auto nominal = KrippendorffAlpha(units, AlphaMetric::kNominal);
  EXPECT_NEAR(nominal.alpha, 0.743, 5e-4);
  EXPECT_EQ(nominal.pairable_values, 40);
  EXPECT_EQ(nominal.pairable_units, 11);
  EXPECT_NEAR(KrippendorffAlpha(units, AlphaMetric::kOrdinal).alpha, 0.815, 5e-4);
  EXPECT_NEAR(KrippendorffAlpha(units, AlphaMetric::kInterval).alpha, 0.849, 5e-4);
}

TEST(KrippendorffAlpha, OrdinalIgnoresSpacingIntervalDoesNot) {
  // Relabelling 5 as 50 keeps the order (ordinal alpha unchanged) but not the
  // distances (interval alpha changes).
  auto units = TextbookUnits();
  for (auto& unit : units) {
    for (double& v : unit) v = v == 5 ? 50 : v;
  }
  EXPECT_NEAR(KrippendorffAlpha(units, AlphaMetric::kOrdinal).alpha,
              KrippendorffAlpha(TextbookUnits(), AlphaMetric::kOrdinal).alpha, 1e-12);
  EXPECT_GT(std::abs(KrippendorffAlpha(units, AlphaMetric::kInterval).alpha - 0.849), 0.01);
}

TEST(KrippendorffAlpha, PerfectAgreementIsOneAndUndefinedIsNan) {
  EXPECT_DOUBLE_EQ(KrippendorffAlpha({{1, 1}, {2, 2, 2}, {5, 5}}, AlphaMetric::kOrdinal).alpha, 1);
  // One value everywhere: no expected disagreement.
  EXPECT_TRUE(std::isnan(KrippendorffAlpha({{3, 3}, {3, 3}}, AlphaMetric::kOrdinal).alpha));
  // No unit with two values.
  const auto lonely = KrippendorffAlpha({{1}, {2}}, AlphaMetric::kNominal);
  EXPECT_TRUE(std::isnan(lonely.alpha));
  EXPECT_EQ(lonely.pairable_units, 0);
}

TEST(KrippendorffAlpha, SystematicDisagreementIsNegative) {
  // Two coders who always disagree, each value used equally: D_o > D_e.
  EXPECT_LT(KrippendorffAlpha({{1, 2}, {2, 1}, {1, 2}, {2, 1}}, AlphaMetric::kNominal).alpha, 0);
}

}  // namespace
