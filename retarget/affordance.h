#pragma once

#include <array>
#include <string>
#include <vector>

#include "assets/hand_model.h"

namespace gd::retarget {

// The 12 Feix types the seed paper reasons over (Wake et al., arXiv
// 2103.00268), with their numbers in Feix et al.'s 33-type taxonomy.
enum class GraspType {
  kLargeDiameter,     // #1
  kMediumWrap,        // #3
  kAdductedThumb,     // #4
  kPrismatic4Finger,  // #6
  kPrismatic3Finger,  // #7
  kPrismatic2Finger,  // #8
  kPowerDisk,         // #10
  kPowerSphere,       // #11
  kPrecisionSphere,   // #13
  kTripod,            // #14
  kExtensionType,     // #18
  kSphere4Finger,     // #26
};

inline constexpr int kNumHumanDigits = 5;
enum class HumanDigit { kThumb = 0, kIndex, kMiddle, kRing, kLittle };

// What a type means for the hand (../shared/reference/retarget.md §4):
// palm opposition (VF1 = palm) or pad opposition (VF1 = thumb), and the
// digits of VF2, the ones set against VF1.
struct GraspTypeInfo {
  GraspType type;
  const char* name;  // "MediumWrap", as in the rules file
  int feix_number;
  bool palm_opposition;  // else pad
  bool thumb_abducted;
  std::array<bool, kNumHumanDigits> vf2;  // per HumanDigit
};

const GraspTypeInfo& Info(GraspType type);
const std::vector<GraspTypeInfo>& AllGraspTypes();
// Throws gd::InputError listing the 12 names for anything else.
GraspType ParseGraspType(const std::string& name, const std::string& where);

// The offline reasoner's table (retarget/data/taxonomy_rules.yaml, embedded).
struct TaxonomyRule {
  std::string task = "*", object = "*", part = "*";  // "*" or names joined by '|'
  GraspType type = GraspType::kMediumWrap;
  std::string why;
  int line = 0;  // in the rules file
};
struct TaxonomyTable {
  std::string source;  // the file, or "builtin:taxonomy_rules.yaml"
  std::vector<TaxonomyRule> rules;
};
TaxonomyTable BuiltinTaxonomyTable();
// Throws gd::InputError naming the file, line and key: unknown keys or
// types, an empty table, a last rule that does not match everything.
TaxonomyTable ParseTaxonomyTable(const std::string& yaml, const std::string& source);

struct TaxonomyDecision {
  GraspType type = GraspType::kMediumWrap;
  std::string source;  // "<table source>:<line>" of the rule that decided
  std::string why;
};
// The first rule whose patterns match (case-sensitive names).
TaxonomyDecision DecideGraspType(const TaxonomyTable& table, const std::string& task,
                                 const std::string& object_category, const std::string& part);

// Which robot fingertip (HandModel::fingertips index) stands for each human
// digit; −1 where the robot has none. Inferred from the hand model: by the
// fingertips' finger names where they are anatomical (thumb, index, middle,
// ring, little); for a two-fingertip hand without a thumb (a parallel jaw),
// thumb → the first fingertip, index and middle → the second; otherwise from
// geometry at the open pose, in the grasp frame G: the thumb is the
// fingertip farthest (in G's x-y) from the centroid of the others, the rest
// take index, middle, ... in order of their distance from the thumb.
struct FingerMapping {
  std::array<int, kNumHumanDigits> fingertip{-1, -1, -1, -1, -1};
  bool parallel_jaw = false;
  std::string how;  // "names", "jaw" or "geometry"
};
FingerMapping InferFingerMapping(const assets::HandModel& hand);

}  // namespace gd::retarget
