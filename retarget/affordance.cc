#include "retarget/affordance.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <sstream>

#include "assets/error.h"
#include "assets/yaml_input.h"
#include "retarget/hand_kinematics.h"

namespace gd::retarget {
namespace internal {
extern const char* const kTaxonomyRulesYaml;
}

namespace {

// Digits: thumb, index, middle, ring, little.
constexpr std::array<bool, 5> k2to5{false, true, true, true, true};
constexpr std::array<bool, 5> k2to4{false, true, true, true, false};
constexpr std::array<bool, 5> k2to3{false, true, true, false, false};

}  // namespace

const std::vector<GraspTypeInfo>& AllGraspTypes() {
  // retarget.md §4's table: class, opposition, thumb, VF2.
  static const std::vector<GraspTypeInfo> kTypes = {
      {GraspType::kLargeDiameter, "LargeDiameter", 1, true, true, k2to5},
      {GraspType::kMediumWrap, "MediumWrap", 3, true, true, k2to5},
      {GraspType::kAdductedThumb, "AdductedThumb", 4, true, false, k2to5},
      {GraspType::kPrismatic4Finger, "Prismatic4Finger", 6, false, true, k2to5},
      {GraspType::kPrismatic3Finger, "Prismatic3Finger", 7, false, true, k2to4},
      {GraspType::kPrismatic2Finger, "Prismatic2Finger", 8, false, true, k2to3},
      {GraspType::kPowerDisk, "PowerDisk", 10, true, true, k2to5},
      {GraspType::kPowerSphere, "PowerSphere", 11, true, true, k2to5},
      {GraspType::kPrecisionSphere, "PrecisionSphere", 13, false, true, k2to5},
      {GraspType::kTripod, "Tripod", 14, false, true, k2to3},
      {GraspType::kExtensionType, "ExtensionType", 18, false, true, k2to5},
      {GraspType::kSphere4Finger, "Sphere4Finger", 26, false, true, k2to4},
  };
  return kTypes;
}

const GraspTypeInfo& Info(GraspType type) { return AllGraspTypes()[static_cast<int>(type)]; }

GraspType ParseGraspType(const std::string& name, const std::string& where) {
  std::string names;
  for (const GraspTypeInfo& info : AllGraspTypes()) {
    if (name == info.name) return info.type;
    names += names.empty() ? info.name : std::string(", ") + info.name;
  }
  throw InputError(fmt::format("{}: grasp type '{}': expected one of {}", where, name, names));
}

TaxonomyTable ParseTaxonomyTable(const std::string& yaml, const std::string& source) {
  const YAML::Node root = assets::LoadYaml(yaml, source);
  assets::CheckYamlKeys(root, {"schema", "rules"}, source, "");
  if (!root["schema"] || assets::YamlAs<int>(root["schema"], source, "schema", "1") != 1)
    assets::FailAtKey(source, root, "schema", "expected schema: 1");
  const YAML::Node rules = root["rules"];
  if (!rules || !rules.IsSequence() || rules.size() == 0)
    assets::FailAtKey(source, root, "rules", "expected a non-empty list of rules");
  TaxonomyTable table;
  table.source = source;
  for (size_t i = 0; i < rules.size(); ++i) {
    const YAML::Node r = rules[i];
    const std::string key = fmt::format("rules.{}", i);
    assets::CheckYamlKeys(r, {"task", "object", "part", "type", "why"}, source, key);
    TaxonomyRule rule;
    rule.line = r.Mark().line + 1;
    if (r["task"])
      rule.task = assets::YamlAs<std::string>(r["task"], source, key + ".task", "a pattern");
    if (r["object"])
      rule.object = assets::YamlAs<std::string>(r["object"], source, key + ".object", "a pattern");
    if (r["part"])
      rule.part = assets::YamlAs<std::string>(r["part"], source, key + ".part", "a pattern");
    if (r["why"]) rule.why = assets::YamlAs<std::string>(r["why"], source, key + ".why", "text");
    if (!r["type"])
      assets::FailAtKey(source, r, key + ".type", "missing: every rule names a grasp type");
    rule.type =
        ParseGraspType(assets::YamlAs<std::string>(r["type"], source, key + ".type", "a type name"),
                       fmt::format("{}: line {}: key '{}.type'", source, rule.line, key));
    table.rules.push_back(rule);
  }
  const TaxonomyRule& last = table.rules.back();
  if (last.task != "*" || last.object != "*" || last.part != "*") {
    assets::FailAtKey(source, rules[rules.size() - 1], fmt::format("rules.{}", rules.size() - 1),
                      "the last rule must match everything (task, object and part \"*\"), so "
                      "every trial gets a type");
  }
  return table;
}

TaxonomyTable BuiltinTaxonomyTable() {
  static const TaxonomyTable kTable =
      ParseTaxonomyTable(internal::kTaxonomyRulesYaml, "builtin:taxonomy_rules.yaml");
  return kTable;
}

namespace {
bool Matches(const std::string& pattern, const std::string& value) {
  if (pattern == "*") return true;
  std::stringstream alternatives(pattern);
  std::string name;
  while (std::getline(alternatives, name, '|'))
    if (name == value) return true;
  return false;
}
}  // namespace

TaxonomyDecision DecideGraspType(const TaxonomyTable& table, const std::string& task,
                                 const std::string& object_category, const std::string& part) {
  for (const TaxonomyRule& rule : table.rules) {
    if (Matches(rule.task, task) && Matches(rule.object, object_category) &&
        Matches(rule.part, part)) {
      return {rule.type, fmt::format("{}:{}", table.source, rule.line), rule.why};
    }
  }
  throw InputError(fmt::format("{}: no rule matches task '{}', object '{}', part '{}'",
                               table.source, task, object_category, part));
}

FingerMapping InferFingerMapping(const assets::HandModel& hand) {
  FingerMapping mapping;
  const char* kNames[] = {"thumb", "index", "middle", "ring", "little"};
  bool named = false;
  for (size_t i = 0; i < hand.fingertips.size(); ++i) {
    for (int d = 0; d < kNumHumanDigits; ++d) {
      if (hand.fingertips[i].finger == kNames[d]) {
        mapping.fingertip[d] = static_cast<int>(i);
        named = true;
      }
    }
  }
  if (named && mapping.fingertip[0] >= 0) {
    mapping.how = "names";
    return mapping;
  }
  mapping.fingertip.fill(-1);
  if (hand.fingertips.size() == 2) {
    mapping.parallel_jaw = true;
    mapping.fingertip[0] = 0;
    mapping.fingertip[1] = mapping.fingertip[2] = 1;
    mapping.how = "jaw";
    return mapping;
  }
  if (hand.fingertips.empty())
    throw InputError(fmt::format("{}: the hand has no fingertips", hand.source));
  HandKinematics kinematics(hand);
  kinematics.SetJoints(hand.OpenJoints());
  const Eigen::Isometry3d X_GR = hand.X_RG.inverse();
  std::vector<Eigen::Vector2d> tips_G;
  for (size_t i = 0; i < hand.fingertips.size(); ++i)
    tips_G.push_back(
        (X_GR * kinematics.Position(kinematics.Fingertip(static_cast<int>(i)))).head<2>());
  int thumb = 0;
  double farthest = -1;
  for (size_t i = 0; i < tips_G.size(); ++i) {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (size_t j = 0; j < tips_G.size(); ++j)
      if (j != i) centroid += tips_G[j] / static_cast<double>(tips_G.size() - 1);
    const double d = (tips_G[i] - centroid).norm();
    if (d > farthest) {
      farthest = d;
      thumb = static_cast<int>(i);
    }
  }
  std::vector<int> others;
  for (size_t i = 0; i < tips_G.size(); ++i)
    if (static_cast<int>(i) != thumb) others.push_back(static_cast<int>(i));
  std::sort(others.begin(), others.end(), [&](int a, int b) {
    return (tips_G[a] - tips_G[thumb]).norm() < (tips_G[b] - tips_G[thumb]).norm();
  });
  mapping.fingertip[0] = thumb;
  for (size_t k = 0; k < others.size() && k + 1 < kNumHumanDigits; ++k)
    mapping.fingertip[k + 1] = others[k];
  mapping.how = "geometry";
  return mapping;
}

}  // namespace gd::retarget
