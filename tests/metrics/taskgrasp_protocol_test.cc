#include "metrics/taskgrasp_protocol.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "assets/error.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::InputError;
using gd::assets::TaskGraspDataset;
using gd::assets::TaskGraspLabel;
using gd::metrics::AveragePrecision;
using gd::metrics::BuildTaskGraspEvalSet;
using gd::metrics::LoadTaskGraspCandidates;
using gd::metrics::LoadTaskGraspEvalSet;
using gd::metrics::ReadTaskGraspPredictions;
using gd::metrics::RunTaskGraspProtocol;
using gd::metrics::TaskGraspPoseDistance;
using gd::metrics::TaskGraspProtocolRequest;
using gd::metrics::TaskGraspProtocolResult;
using gd::testing::NpyF8;
using gd::testing::ScratchDir;
using gd::testing::WriteFile;

std::string Line(const TaskGraspLabel& l) {
  return fmt::format("{}-{}-{}:{}\n", l.object, l.grasp_id, l.task, l.label);
}

// Distinct candidate poses: a rotation and an offset that grow with the id.
Eigen::Isometry3d CandidatePose(int object, int id) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.25 * id + 0.1 * object,
                                 Eigen::Vector3d(1, 0.5 * (id % 3), 0.3).normalized())
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(0.02 * id, 0.01 * (id % 5), -0.005 * id + 0.001 * object);
  return X;
}

std::string PoseJson(const Eigen::Isometry3d& X) {
  std::vector<double> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.push_back(X.matrix()(r, c));
  return fmt::format("[{:.17g}]", fmt::join(v, ", "));
}

const std::vector<std::string> kObjects = {"001_mug", "009_pan", "124_paint_roller"};
const std::vector<std::string> kTasks = {"pour", "pick up", "turn on"};

// The positives of (object oi, task ti) in the labels: two per pair.
std::set<int> Positives(int oi, int ti) { return {(3 * oi + ti) % 25, (3 * oi + ti + 7) % 25}; }

// A TaskGrasp tree for mode 'o', fold 0: objects 0 and 1 in test, 2 in val.
// Train lists one positive of (009_pan, pour), both of (124_paint_roller,
// turn on) and a train-only object, so the eval set has 9 − 1 = 8 samples and
// (009_pan, pour) keeps only grasp 10.
class TaskGraspProtocolTest : public ::testing::Test {
 protected:
  TaskGraspProtocolTest() : dir_("taskgrasp_protocol"), root_(dir_.path() / "taskgrasp") {
    std::string test, val, train;
    for (int oi = 0; oi < 3; ++oi) {
      for (int id = 0; id < 25; ++id) {
        const Eigen::Matrix4d m = CandidatePose(oi, id).matrix();
        std::vector<double> v;
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) v.push_back(m(r, c));
        WriteFile(root_ / "scans" / kObjects[oi] / "grasps" / std::to_string(id) / "grasp.npy",
                  NpyF8("(4, 4)", v));
      }
      for (int ti = 0; ti < 3; ++ti) {
        for (int id = 0; id < 25; ++id) {
          const int negative[] = {-1, 0, -2};
          const TaskGraspLabel l{kObjects[oi], id, kTasks[ti],
                                 Positives(oi, ti).count(id) ? 1 : negative[id % 3]};
          (oi < 2 ? test : val) += Line(l);
        }
      }
    }
    train += Line({"009_pan", 3, "pour", 1});              // Positives(1, 0) = {3, 10}
    train += Line({"124_paint_roller", 8, "turn on", 1});  // Positives(2, 2) = {8, 15}
    train += Line({"124_paint_roller", 15, "turn on", 1});
    train += Line({"200_spatula", 0, "flip", 1});
    WriteFile(root_ / "splits_final/o/0/train_split.txt", train);
    WriteFile(root_ / "splits_final/o/0/val_split.txt", val);
    WriteFile(root_ / "splits_final/o/0/test_split.txt", test);
  }

  // The protocol on a predictions file with these lines.
  TaskGraspProtocolResult Run(const std::vector<std::string>& lines) {
    std::string text;
    for (const std::string& line : lines) text += line + "\n";
    const fs::path path = dir_.path() / "predictions.jsonl";
    WriteFile(path, text);
    const TaskGraspDataset dataset(root_);
    TaskGraspProtocolRequest request;
    request.eval_set = LoadTaskGraspEvalSet(dataset, 'o', 0);
    request.candidates = LoadTaskGraspCandidates(dataset, request.eval_set);
    request.predictions = ReadTaskGraspPredictions(path);
    request.predictions_source = path.string();
    return RunTaskGraspProtocol(request);
  }

  // One line per sample, made by `shape(object index, task index, grasp id)`
  // from a grasp id `pick(positives after the train filter)`.
  std::vector<std::string> PerSample(const std::function<int(const std::set<int>&)>& pick,
                                     const std::function<std::string(int, int, int)>& shape) {
    std::vector<std::string> lines;
    for (int oi = 0; oi < 3; ++oi) {
      for (int ti = 0; ti < 3; ++ti) {
        std::set<int> positives = Positives(oi, ti);
        if (oi == 1 && ti == 0) positives.erase(3);
        if (oi == 2 && ti == 2) continue;
        lines.push_back(fmt::format(R"({{"object": "{}", "task": "{}", {}}})", kObjects[oi],
                                    kTasks[ti], shape(oi, ti, pick(positives))));
      }
    }
    return lines;
  }

  ScratchDir dir_;
  fs::path root_;
};

std::string IdShape(int, int, int id) { return fmt::format(R"("grasp_id": {})", id); }
std::string ScoreShape(int, int, int id) {
  std::vector<double> scores(25, 0.1);
  scores[id] = 0.9;
  return fmt::format(R"("scores": [{}])", fmt::join(scores, ", "));
}
std::string PoseShape(int oi, int, int id) {
  return fmt::format(R"("pose": {})", PoseJson(CandidatePose(oi, id)));
}
int FirstPositive(const std::set<int>& positives) { return *positives.begin(); }
// A grasp labelled -1: ids ≡ 0 (mod 3) are -1 unless positive.
int ANegative(const std::set<int>& positives) {
  for (int id = 0;; id += 3)
    if (!positives.count(id) && id != 3) return id;
}

TEST_F(TaskGraspProtocolTest, EvalSetDropsTrainPositives) {
  const auto set = LoadTaskGraspEvalSet(TaskGraspDataset(root_), 'o', 0);
  EXPECT_EQ(set.removed_train_positives, 3);
  ASSERT_EQ(set.samples.size(), 8u);
  for (const auto& sample : set.samples) {
    EXPECT_FALSE(sample.object == "124_paint_roller" && sample.task == "turn on");
    if (sample.object == "009_pan" && sample.task == "pour") {
      EXPECT_EQ(sample.positives, (std::set<int>{10}));
      EXPECT_EQ(sample.labels.count(3), 0u);
      EXPECT_EQ(sample.labels.size(), 24u);
    } else {
      EXPECT_EQ(sample.positives.size(), 2u);
      EXPECT_EQ(sample.labels.size(), 25u);
    }
  }
}

TEST_F(TaskGraspProtocolTest, OraclePredictionsScoreOneInEveryShape) {
  for (const auto& shape : {IdShape, ScoreShape, PoseShape}) {
    const auto result = Run(PerSample(FirstPositive, shape));
    EXPECT_EQ(result.n_samples, 8);
    EXPECT_EQ(result.n_successes, 8);
    EXPECT_DOUBLE_EQ(result.rate, 1.0);
    EXPECT_TRUE(result.unknown.empty() && result.duplicates.empty() && result.missing.empty());
    // Wilson's interval for 8/8: [0.6756, 1].
    EXPECT_NEAR(result.rate_ci95.first, 0.6756, 1e-4);
    // 7 samples with 2 positives, 1 with 1: (14 + 1) / 8 / 25.
    EXPECT_DOUBLE_EQ(result.chance_rate, 15.0 / 200);
  }
  const auto scored = Run(PerSample(FirstPositive, ScoreShape));
  ASSERT_TRUE(scored.ap.has_value());
  EXPECT_EQ(scored.ap->n_samples_scored, 8);
  // AP values themselves are checked on a hand-computed example below.
  EXPECT_EQ(scored.ap->n_instances, 3);
  EXPECT_EQ(scored.ap->n_tasks, 3);
  EXPECT_FALSE(scored.ap->class_map.has_value());
  const auto pose = Run(PerSample(FirstPositive, PoseShape));
  for (const auto& sample : pose.samples) {
    ASSERT_TRUE(sample.match_distance.has_value());
    EXPECT_LT(*sample.match_distance, 1e-9);
    EXPECT_EQ(sample.top_matches.size(), 3u);
  }
}

TEST_F(TaskGraspProtocolTest, NegativePicksScoreZero) {
  for (const auto& shape : {IdShape, ScoreShape, PoseShape}) {
    const auto result = Run(PerSample(ANegative, shape));
    EXPECT_EQ(result.n_samples, 8);
    EXPECT_EQ(result.n_successes, 0);
    EXPECT_DOUBLE_EQ(result.rate, 0.0);
  }
  // A positive that train lists is not one for the eval.
  const auto result = Run({R"({"object": "009_pan", "task": "pour", "grasp_id": 3})"});
  EXPECT_EQ(result.n_successes, 0);
  EXPECT_EQ(result.missing.size(), 7u);
}

TEST_F(TaskGraspProtocolTest, PoseMatchesItsCandidateUpToTheJawFlip) {
  const Eigen::Isometry3d X_candidate = CandidatePose(0, 14);  // Positives(0, 0) = {0, 7}: a miss
  Eigen::Isometry3d X_flipped = X_candidate;
  X_flipped.linear() = X_candidate.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());
  EXPECT_LT(TaskGraspPoseDistance(X_flipped, X_candidate, 0.05), 1e-9);

  // Nearest other candidate, then a perturbation of 0.4 × that distance.
  double nearest = 1e9;
  for (int id = 0; id < 25; ++id) {
    if (id != 14)
      nearest = std::min(nearest, TaskGraspPoseDistance(X_candidate, CandidatePose(0, id), 0.05));
  }
  Eigen::Isometry3d X_perturbed = X_flipped;
  X_perturbed.translation() += Eigen::Vector3d(1, 2, 2).normalized() * 0.2 * nearest;
  X_perturbed.linear() =
      X_perturbed.linear() *
      Eigen::AngleAxisd(0.2 * nearest / 0.05, Eigen::Vector3d(0, 1, 1).normalized());
  const double d = TaskGraspPoseDistance(X_perturbed, X_candidate, 0.05);
  EXPECT_NEAR(d, 0.4 * nearest, 1e-9);

  const auto result = Run({
      fmt::format(R"({{"object": "001_mug", "task": "pour", "pose": {}}})", PoseJson(X_flipped)),
      fmt::format(R"({{"object": "001_mug", "task": "pick up", "pose": {}}})",
                  PoseJson(X_perturbed)),
  });
  ASSERT_EQ(result.samples[0].task, "pick up");  // sorted by (object, task)
  EXPECT_EQ(result.samples[0].chosen_id, 14);
  EXPECT_NEAR(*result.samples[0].match_distance, 0.4 * nearest, 1e-9);
  EXPECT_EQ(result.samples[0].top_matches.front().first, 14);
  EXPECT_GT(result.samples[0].top_matches[1].second, 0.5 * nearest);
  EXPECT_EQ(result.samples[1].task, "pour");
  EXPECT_EQ(result.samples[1].chosen_id, 14);
  EXPECT_FALSE(result.samples[1].success);
  EXPECT_LT(*result.samples[1].match_distance, 1e-9);
}

TEST_F(TaskGraspProtocolTest, ReportsUnknownDuplicateAndMissingPredictions) {
  const auto result = Run({
      R"({"object": "001_mug", "task": "pour", "grasp_id": 0})",              // hit
      R"({"object": "001_mug", "task": "pour", "grasp_id": 3})",              // duplicate
      R"({"object": "200_spatula", "task": "flip", "grasp_id": 0})",          // train only
      R"({"object": "009_pan", "task": "cut", "grasp_id": 0})",               // no such task
      R"({"object": "124_paint_roller", "task": "turn on", "grasp_id": 8})",  // no positive left
      R"({"object": "009_pan", "task": "pour", "grasp_id": 10})",             // hit
  });
  EXPECT_EQ(result.n_samples, 8);
  EXPECT_EQ(result.n_successes, 2);
  EXPECT_DOUBLE_EQ(result.rate, 2.0 / 8);
  ASSERT_EQ(result.duplicates.size(), 1u);
  EXPECT_EQ(result.duplicates[0].line, 2);
  EXPECT_EQ(result.duplicates[0].reason, "duplicate of line 1");
  ASSERT_EQ(result.unknown.size(), 3u);
  EXPECT_EQ(result.unknown[0].reason, "unknown object");
  EXPECT_EQ(result.unknown[1].reason, "unknown task");
  EXPECT_EQ(result.unknown[2].reason, "not a sample");
  EXPECT_EQ(result.unknown[2].line, 5);
  EXPECT_EQ(result.missing.size(), 6u);
  EXPECT_EQ(result.missing.front(), (std::pair<std::string, std::string>{"001_mug", "pick up"}));
}

TEST_F(TaskGraspProtocolTest, MalformedPredictionLinesNameFileAndLine) {
  const fs::path path = dir_.path() / "bad.jsonl";
  const auto error_of = [&](const std::string& text) -> std::string {
    WriteFile(path, text);
    try {
      ReadTaskGraspPredictions(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string e = error_of(R"({"object": "001_mug", "task": "pour", "grasp_id": 1})"
                           "\n\n{\"object\": \"001_mug\", \n");
  EXPECT_NE(e.find("bad.jsonl:3: malformed JSON"), std::string::npos) << e;
  e = error_of(R"({"object": "001_mug", "task": "pour", "scores": [1, 2]})");
  EXPECT_NE(e.find("bad.jsonl:1: key 'scores': expected a list of 25 numbers"), std::string::npos)
      << e;
  e = error_of(R"({"object": "001_mug", "task": "pour", "grasp_id": 25})");
  EXPECT_NE(e.find("bad.jsonl:1: key 'grasp_id'"), std::string::npos) << e;
  e = error_of(R"({"object": "001_mug", "task": "pour", "grasp_id": 1, "pose": []})");
  EXPECT_NE(e.find("bad.jsonl:1: expected exactly one of"), std::string::npos) << e;
  e = error_of(fmt::format(R"({{"object": "001_mug", "task": "pour", "pose": [{}]}})",
                           "2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1"));
  EXPECT_NE(e.find("bad.jsonl:1: key 'pose': expected a rigid"), std::string::npos) << e;
  // Huge but finite: refused at its line rather than breaking the trial's scene.
  e = error_of(fmt::format(R"({{"object": "001_mug", "task": "pour", "pose": [{}]}})",
                           "1, 0, 0, 1e300, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1"));
  EXPECT_NE(e.find("bad.jsonl:1: key 'pose': translation 1e+300 m from the object"),
            std::string::npos)
      << e;
}

TEST(AveragePrecision, MatchesHandComputedValues) {
  // Ranked +, −, +, −: (1/2)·1 + (1/2)·(2/3) = 5/6.
  EXPECT_NEAR(*AveragePrecision({{0.9, true}, {0.8, false}, {0.7, true}, {0.6, false}}), 5.0 / 6,
              1e-12);
  // A tie is one threshold: (1/2)·(1/2) + (1/2)·(2/3) = 7/12.
  EXPECT_NEAR(*AveragePrecision({{0.5, true}, {0.5, false}, {0.1, true}}), 7.0 / 12, 1e-12);
  EXPECT_FALSE(AveragePrecision({{0.5, false}}).has_value());
}

// Two objects of one class. Pools, hand-computed:
//   A/t1: 0.9+ 0.8− 0.7+ 0.6−                    AP 5/6
//   A/t2: 0.9− 0.5+                              AP 1/2
//   B/t1: 0.2+ 0.1−                              AP 1
//   instance A (t1 ∪ t2): P = 1/2 at each recall AP 1/2;  B: 1   → mean 3/4
//   task t1 (A ∪ B): 1/3·1 + 1/3·2/3 + 1/3·3/5 = 34/45;  t2: 1/2 → mean 113/180
//   class (all 8): 1/4·(1/2 + 1/2 + 1/2) + 1/4·4/7 = 29/56
// Unlabelled grasps score 0.95 and must not count (they do win the top-1).
TEST(TaskGraspProtocol, AveragePrecisionPerInstanceClassAndTask) {
  const std::vector<TaskGraspLabel> eval = {
      {"A", 0, "t1", 1},  {"A", 1, "t1", -1}, {"A", 2, "t1", 1}, {"A", 3, "t1", 0},
      {"A", 0, "t2", -2}, {"A", 1, "t2", 1},  {"B", 0, "t1", 1}, {"B", 1, "t1", -1}};
  TaskGraspProtocolRequest request;
  request.eval_set = BuildTaskGraspEvalSet({}, eval, {});
  request.object_classes = {{"A", "mug.n.01"}, {"B", "mug.n.01"}};
  const auto scored = [](const char* object, const char* task, std::vector<double> first) {
    gd::metrics::TaskGraspPrediction p;
    p.object = object;
    p.task = task;
    p.kind = gd::metrics::TaskGraspPrediction::Kind::kScores;
    p.scores.assign(25, 0.95);
    std::copy(first.begin(), first.end(), p.scores.begin());
    return p;
  };
  request.predictions = {scored("A", "t1", {0.9, 0.8, 0.7, 0.6}), scored("A", "t2", {0.9, 0.5}),
                         scored("B", "t1", {0.2, 0.1})};
  const auto result = RunTaskGraspProtocol(request);
  ASSERT_TRUE(result.ap.has_value());
  EXPECT_NEAR(result.ap->instance_map, 3.0 / 4, 1e-12);
  EXPECT_NEAR(result.ap->task_map, 113.0 / 180, 1e-12);
  ASSERT_TRUE(result.ap->class_map.has_value());
  EXPECT_NEAR(*result.ap->class_map, 29.0 / 56, 1e-12);
  EXPECT_EQ(result.ap->n_classes, 1);
  EXPECT_EQ(result.n_successes, 0);  // argmax is unlabelled grasp 4 (first of the 0.95s)
  EXPECT_EQ(result.samples[0].chosen_id, 4);
}

// 40 objects × 5 tasks, sample i with k = 1 + i mod 12 positives (ids 0..k−1):
// the mean k is (16·78 + 36) / 200 = 6.42, so chance = 6.42 / 25 = 0.2568.
TEST(TaskGraspProtocol, UniformChoicesLandNearChance) {
  std::vector<TaskGraspLabel> test;
  std::vector<double> p;
  for (int o = 0; o < 40; ++o) {
    for (int t = 0; t < 5; ++t) {
      const int k = 1 + (o * 5 + t) % 12;
      p.push_back(k / 25.0);
      for (int id = 0; id < 25; ++id) {
        test.push_back(
            {fmt::format("{:03d}_obj", o), id, fmt::format("task {}", t), id < k ? 1 : -1});
      }
    }
  }
  TaskGraspProtocolRequest request;
  request.eval_set = BuildTaskGraspEvalSet({}, {}, test);
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> pick(0, 24);
  for (const auto& sample : request.eval_set.samples) {
    gd::metrics::TaskGraspPrediction prediction;
    prediction.object = sample.object;
    prediction.task = sample.task;
    prediction.grasp_id = pick(rng);
    request.predictions.push_back(prediction);
  }
  const auto result = RunTaskGraspProtocol(request);
  ASSERT_EQ(result.n_samples, 200);
  EXPECT_NEAR(result.chance_rate, 0.2568, 1e-12);
  double variance = 0;
  for (double q : p) variance += q * (1 - q);
  const double sd = std::sqrt(variance) / 200;
  EXPECT_NEAR(result.rate, 0.2568, 1.96 * sd) << "sd " << sd;
  EXPECT_GT(result.n_successes, 0);
}

TEST(TaskGraspProtocol, PoseWithoutCandidatesIsAnInputError) {
  TaskGraspProtocolRequest request;
  request.eval_set = BuildTaskGraspEvalSet({}, {{"A", 0, "t1", 1}}, {});
  gd::metrics::TaskGraspPrediction p;
  p.object = "A";
  p.task = "t1";
  p.kind = gd::metrics::TaskGraspPrediction::Kind::kPose;
  p.line = 4;
  request.predictions = {p};
  request.predictions_source = "preds.jsonl";
  try {
    RunTaskGraspProtocol(request);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("preds.jsonl:4: no candidate grasps for object 'A'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
