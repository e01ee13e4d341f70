#include "retarget/affordance.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "assets/error.h"

namespace gd::retarget {
namespace {

using ::testing::HasSubstr;

TEST(AffordanceTest, TheTwelveTypesAreFeixs) {
  ASSERT_EQ(AllGraspTypes().size(), 12u);
  EXPECT_EQ(Info(GraspType::kMediumWrap).feix_number, 3);
  EXPECT_TRUE(Info(GraspType::kMediumWrap).palm_opposition);
  EXPECT_FALSE(Info(GraspType::kTripod).palm_opposition);
  EXPECT_FALSE(Info(GraspType::kTripod).vf2[3]);
  EXPECT_FALSE(Info(GraspType::kAdductedThumb).thumb_abducted);
  EXPECT_EQ(ParseGraspType("Sphere4Finger", "x"), GraspType::kSphere4Finger);
  EXPECT_THROW(ParseGraspType("Lateral", "x"), InputError);
}

TEST(AffordanceTest, TheBuiltinRulesDecideFromTaskObjectAndPart) {
  const TaxonomyTable table = BuiltinTaxonomyTable();
  EXPECT_EQ(DecideGraspType(table, "drink", "mug", "handle").type, GraspType::kPrismatic3Finger);
  EXPECT_EQ(DecideGraspType(table, "cut", "knife", "handle").type, GraspType::kMediumWrap);
  EXPECT_EQ(DecideGraspType(table, "handover", "knife", "handle").type,
            GraspType::kPrismatic2Finger);
  EXPECT_EQ(DecideGraspType(table, "open", "bottle", "cap").type, GraspType::kTripod);
  EXPECT_EQ(DecideGraspType(table, "pour", "bottle", "body").type, GraspType::kLargeDiameter);
  const TaxonomyDecision fallback = DecideGraspType(table, "juggle", "ball", "whole");
  EXPECT_EQ(fallback.type, GraspType::kMediumWrap);
  EXPECT_THAT(fallback.source, HasSubstr("builtin:taxonomy_rules.yaml:"));
}

TEST(AffordanceTest, RuleFileErrorsNameTheLineAndKey) {
  const std::string bad_type =
      "schema: 1\nrules:\n  - {part: cap, type: Lateral}\n  - {type: MediumWrap}\n";
  try {
    ParseTaxonomyTable(bad_type, "rules.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("rules.yaml: line 3"));
    EXPECT_THAT(e.what(), HasSubstr("rules.0.type"));
    EXPECT_THAT(e.what(), HasSubstr("'Lateral'"));
  }
  const std::string no_default = "schema: 1\nrules:\n  - {part: cap, type: Tripod}\n";
  try {
    ParseTaxonomyTable(no_default, "rules.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("must match everything"));
  }
  EXPECT_THROW(ParseTaxonomyTable("schema: 1\nrules:\n  - {type: Tripod, colour: red}\n", "r.yaml"),
               InputError);
}

TEST(AffordanceTest, FingerMappingComesFromTheHandModel) {
  const FingerMapping allegro = InferFingerMapping(assets::LoadHand("allegro"));
  EXPECT_EQ(allegro.how, "names");
  EXPECT_EQ(allegro.fingertip[4], -1);  // no little finger
  const FingerMapping jaw = InferFingerMapping(assets::LoadHand("robotiq-2f85"));
  EXPECT_TRUE(jaw.parallel_jaw);
  // Without names, geometry finds the same thumb and finger order.
  assets::HandModel shadow = assets::LoadHand("shadow");
  const FingerMapping by_name = InferFingerMapping(shadow);
  for (size_t i = 0; i < shadow.fingertips.size(); ++i)
    shadow.fingertips[i].finger = "finger_" + std::to_string(i);
  const FingerMapping by_geometry = InferFingerMapping(shadow);
  EXPECT_EQ(by_geometry.how, "geometry");
  EXPECT_EQ(by_geometry.fingertip, by_name.fingertip);
}

}  // namespace
}  // namespace gd::retarget
