#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace gd::harness {

struct TaskGraspEvalRequest {
  std::filesystem::path root;  // the release's `taskgrasp` folder
  char mode = 't';             // t (held-out tasks), o (held-out classes), i (instances)
  int fold = 0;
  std::filesystem::path predictions;  // JSON Lines, see metrics/taskgrasp_protocol.h
  std::string method;                 // the row's name; default: the predictions file's stem
  std::filesystem::path out;
};

// Scores a method's TaskGrasp predictions (GraspMolmo's top-1 protocol, with
// AP for scores and matching for free-form poses) into a run folder: one
// trial per eval sample in results.sqlite (a missing prediction is a failed
// trial, outcome "missing_prediction"), summary.json, tables/, and
// taskgrasp_report.json with AP figures and every unknown, duplicate and
// missing prediction. Returns the summary.
nlohmann::ordered_json RunTaskGraspEval(const TaskGraspEvalRequest& request);

}  // namespace gd::harness
