// TaskGrasp benchmarks in suites: the mini suite's TaskGrasp tree, run
// through the runner, scored by label, PIA on the cloud, and simulated.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "assets/error.h"
#include "assets/scene.h"
#include "assets/taskgrasp.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/mini/mini_taskgrasp.h"
#include "harness/runner.h"
#include "harness/taskgrasp_eval.h"
#include "metrics/cloud_grasp.h"
#include "metrics/success_protocol.h"
#include "metrics/taskgrasp_protocol.h"
#include "tests/support/test_support.h"

namespace {

namespace fs = std::filesystem;
using gd::harness::ParseSuite;
using gd::harness::Suite;
using gd::testing::InputErrorOf;

constexpr char kSuite[] = R"(suite: tg
benchmarks:
  - {name: mini-taskgrasp, split: t/0, hands: [robotiq-2f85], protocol: jaw-lift-shake}
hands: [allegro, robotiq-2f85]
methods: [random-candidate, heuristic-palm-facing]
)";

// Every candidate of every mini object, at its pose with the jaws open: the
// cloud points between the pads identify the task's part exactly when both
// contacts are on that part; the label also needs the grasp reachable over
// the table, so PIA and the label agree on the reachable candidates and
// differ on some unreachable ones.
TEST(TaskGraspTrialsTest, PiaOnTheCloudAgreesWithTheLabelsForEveryCandidate) {
  gd::testing::ScratchDir dir("tg_pia");
  std::map<std::pair<std::string, int>, bool> reachable;
  for (const auto& object : gd::benchmarks::WriteMiniTaskGrasp(dir.path()))
    for (const auto& candidate : object.candidates)
      reachable[{object.name, candidate.grasp_id}] = candidate.reachable;
  const gd::assets::TaskGraspDataset dataset(dir.path());
  const gd::assets::HandModel hand = gd::assets::LoadHand("robotiq-2f85");
  const auto scene = gd::assets::CompileHandOnlyScene(hand);
  gd::assets::DataPtr d(mj_makeData(scene->model.get()));
  const std::vector<double> open(hand.joints.size(), 0.0);

  const auto task_parts = dataset.TaskParts();
  std::map<std::tuple<std::string, int, std::string>, int> labels;
  for (const auto& l : dataset.Labels()) labels[{l.object, l.grasp_id, l.task}] = l.label;
  int checked = 0, positives = 0, agree = 0, reachable_checked = 0, on_part_unreachable = 0;
  for (const std::string& object : dataset.ObjectIds()) {
    const gd::assets::TaskGraspCloud cloud = dataset.LoadCloud(object);
    for (int id = 0; id < gd::assets::kTaskGraspGraspsPerObject; ++id) {
      const Eigen::Isometry3d X_OR =
          dataset.LoadGrasp(object, id) * gd::assets::X_TG() * hand.X_RG.inverse();
      gd::assets::SetHandState(*scene, {X_OR, open}, d.get());
      const gd::metrics::CloudGraspResult result = gd::metrics::EvaluateCloudGrasp(
          {}, *scene, hand, d.get(), cloud.points, Eigen::Isometry3d::Identity());
      for (const auto& [task, part] : task_parts.at(object)) {
        const bool positive = labels.at({object, id, task}) == 1;
        const double pia =
            gd::metrics::PartIdentification(result.contacts_per_point, cloud.point_labels, part);
        ++checked;
        positives += positive;
        if (reachable.at({object, id})) {
          agree += (pia == 1.0) == positive;
          ++reachable_checked;
        } else {
          EXPECT_FALSE(positive);
          on_part_unreachable += pia == 1.0;
        }
      }
    }
  }
  EXPECT_EQ(checked, 275);
  EXPECT_GT(positives, 50);
  EXPECT_EQ(agree, reachable_checked);
  EXPECT_GT(on_part_unreachable, 10);  // PIA 1, label negative
}

TEST(TaskGraspTrialsTest, TrialsAreTheFoldsSamplesForTheNamedHandsAndScoreByLabel) {
  gd::testing::ScratchDir dir("tg_trials");
  const Suite given = ParseSuite(kSuite, "tg.yaml", dir.path());
  EXPECT_NE(InputErrorOf([&] { gd::harness::ExpandTrials(given); }).find("no root"),
            std::string::npos);
  const Suite suite = gd::harness::WithGeneratedInputs(given, dir.path() / "inputs");
  const gd::assets::TaskGraspDataset dataset(dir.path() / "inputs/mini-taskgrasp");
  const gd::metrics::TaskGraspEvalSet eval_set = gd::metrics::LoadTaskGraspEvalSet(dataset, 't', 0);
  ASSERT_FALSE(eval_set.samples.empty());

  const auto trials = gd::harness::ExpandTrials(suite);
  // Both methods on every sample (every mini object has a mesh), the 2F-85 only.
  ASSERT_EQ(trials.size(), 2 * eval_set.samples.size());
  std::map<std::string, int> per_method;
  for (const auto& trial : trials) {
    EXPECT_EQ(suite.hands[trial.hand].name, "robotiq-2f85");
    ++per_method[suite.methods[trial.method].name];
  }
  EXPECT_EQ(per_method["random-candidate"], static_cast<int>(eval_set.samples.size()));

  std::set<int> chosen_random;
  for (const auto& trial : trials) {
    const gd::results::TrialRecord r = gd::harness::RunOneTrial(suite, trial);
    ASSERT_NE(r.status, gd::results::TrialStatus::kError) << r.reason;
    const auto sample =
        std::find_if(eval_set.samples.begin(), eval_set.samples.end(),
                     [&](auto& s) { return s.object == trial.object && s.task == trial.task; });
    ASSERT_NE(sample, eval_set.samples.end());
    const bool positive = sample->positives.count(r.grasp_index) > 0;
    EXPECT_EQ(r.metrics.at("success"), positive ? 1 : 0) << r.reason;
    EXPECT_EQ(r.status == gd::results::TrialStatus::kSuccess, positive);
    // The jaws closed on the candidate: a positive's points between the pads
    // are the task part's (a negative may be on the part but unreachable).
    if (positive) {
      EXPECT_EQ(r.metrics.at("pia"), 1) << trial.object << " " << trial.task;
    }
    EXPECT_TRUE(r.metrics.count("physics_success")) << r.details_json;
    EXPECT_TRUE(r.metrics.count("cloud_collision_points"));
    if (suite.methods[trial.method].name == "random-candidate") {
      chosen_random.insert(r.grasp_index);
    } else {
      // The heuristic aims at the task part, and its nearest candidate is a positive.
      EXPECT_TRUE(positive) << trial.object << " " << trial.task << ": " << r.details_json;
      EXPECT_NE(r.details_json.find("\"top_matches\""), std::string::npos);
    }
  }
  // Seeds differ per trial, so the random choices do too.
  EXPECT_GT(chosen_random.size(), 1u);
}

TEST(TaskGraspTrialsTest, SuiteKeysAreChecked) {
  const auto error = [](const std::string& yaml) {
    return InputErrorOf([&] { ParseSuite(yaml, "s.yaml", fs::current_path()); });
  };
  EXPECT_NE(error(R"(benchmarks: [{name: mini-taskgrasp, split: x/9}]
hands: [robotiq-2f85]
methods: [random-candidate])")
                .find("key 'benchmarks.0.split': expected a TaskGrasp fold"),
            std::string::npos);
  EXPECT_NE(error(R"(benchmarks: [{name: mini-taskgrasp, hands: [gripper]}]
hands: [robotiq-2f85]
methods: [random-candidate])")
                .find("key 'benchmarks.0.hands': no hand named 'gripper'"),
            std::string::npos);
  EXPECT_NE(error(R"(benchmarks: [{name: taskgrasp}]
hands: [robotiq-2f85]
methods: [random-candidate])")
                .find("a taskgrasp benchmark needs a root"),
            std::string::npos);
  EXPECT_NE(error(R"(benchmarks: [{name: mini, protocol: {name: jaw-lift-shake, lift_hieght: 1}}]
hands: [robotiq-2f85]
methods: [random-candidate])")
                .find("key 'benchmarks.0.protocol.lift_hieght': unknown key"),
            std::string::npos);
  // The benchmark's protocol overrides the suite's for its trials only.
  const Suite suite =
      ParseSuite(R"(benchmarks:
  - {name: mini}
  - {name: mini-taskgrasp, protocol: jaw-lift-shake}
hands: [robotiq-2f85]
methods: [random-candidate]
protocol: dexgraspbench)",
                 "s.yaml", fs::current_path(), {"benchmarks.1.protocol.lift_height=0.2"});
  EXPECT_EQ(suite.ProtocolOf(0).name, "dexgraspbench");
  EXPECT_EQ(suite.ProtocolOf(1).name, "jaw-lift-shake");
  EXPECT_EQ(suite.ProtocolOf(1).lift_height, 0.2);
  EXPECT_EQ(suite.benchmarks[1].split, "t/0");
}

}  // namespace

namespace {

// `gdbench eval` on the mini tree: a positive (or negative) candidate per
// sample, by id and as a pose, gets PIA 1 (or 0) from the labelled cloud.
TEST(TaskGraspTrialsTest, EvalScoresPiaOfPredictionsOnALabelledTree) {
  gd::testing::ScratchDir dir("tg_eval_pia");
  const fs::path root = dir.path() / "tree";
  gd::benchmarks::WriteMiniTaskGrasp(root);
  const gd::assets::TaskGraspDataset dataset(root);
  const gd::metrics::TaskGraspEvalSet eval_set = gd::metrics::LoadTaskGraspEvalSet(dataset, 'o', 0);
  for (const bool positive : {true, false}) {
    for (const bool as_pose : {false, true}) {
      std::string lines;
      for (const gd::metrics::TaskGraspSample& s : eval_set.samples) {
        int id = 0;
        while (s.positives.count(id) != (positive ? 1u : 0u)) ++id;
        nlohmann::json line = {{"object", s.object}, {"task", s.task}};
        if (as_pose) {
          const Eigen::Matrix4d X = dataset.LoadGrasp(s.object, id).matrix();
          std::vector<double> pose;
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) pose.push_back(X(r, c));
          line["pose"] = pose;
        } else {
          line["grasp_id"] = id;
        }
        lines += line.dump() + "\n";
      }
      const std::string name = fmt::format("{}_{}", positive ? "pos" : "neg", as_pose);
      gd::testing::WriteFile(dir.path() / (name + ".jsonl"), lines);
      gd::harness::TaskGraspEvalRequest request;
      request.root = root;
      request.mode = 'o';
      request.predictions = dir.path() / (name + ".jsonl");
      request.out = dir.path() / name;
      const auto summary = gd::harness::RunTaskGraspEval(request);
      ASSERT_EQ(summary["rows"].size(), 1u);
      EXPECT_EQ(summary["rows"][0]["success"], positive ? 1.0 : 0.0) << name;
      EXPECT_EQ(summary["rows"][0]["pia"], positive ? 1.0 : 0.0) << name;
    }
  }
}

}  // namespace
