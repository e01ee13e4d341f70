// TaskGrasp's text and pickle files (first byte picks): task2 labels,
// task1 verdicts, a split file, misc.pkl's class map, task_parts.json.
#include "assets/taskgrasp.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const auto root = gd::fuzz::Scratch() / "taskgrasp";
  std::filesystem::create_directories(root / "scans");
  std::filesystem::create_directories(root / "splits_final/t/0");
  const gd::assets::TaskGraspDataset dataset(root);
  switch (data[0] % 5) {
    case 0:
      gd::fuzz::WriteInput("taskgrasp/task2_results.txt", data + 1, size - 1);
      gd::fuzz::Expecting([&] { dataset.Labels(); });
      break;
    case 1:
      gd::fuzz::WriteInput("taskgrasp/task1_results.txt", data + 1, size - 1);
      gd::fuzz::Expecting([&] { dataset.Stage1(); });
      break;
    case 2:
      gd::fuzz::WriteInput("taskgrasp/splits_final/t/0/test_split.txt", data + 1, size - 1);
      gd::fuzz::Expecting(
          [&] { dataset.LoadSplit('t', 0, gd::assets::TaskGraspSplitPart::kTest); });
      break;
    case 3:
      gd::fuzz::WriteInput("taskgrasp/misc.pkl", data + 1, size - 1);
      gd::fuzz::Expecting([&] { dataset.WordNetClasses(); });
      break;
    default:
      gd::fuzz::WriteInput("taskgrasp/task_parts.json", data + 1, size - 1);
      gd::fuzz::Expecting([&] { dataset.TaskParts(); });
  }
  return 0;
}
