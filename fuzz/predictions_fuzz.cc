// Another method's TaskGrasp predictions (JSON lines: a grasp id, 25 scores
// or a pose per object and task).
#include "fuzz/fuzz_support.h"
#include "metrics/taskgrasp_protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gd::fuzz::WriteInput("predictions.jsonl", data, size);
  gd::fuzz::Expecting([&] { gd::metrics::ReadTaskGraspPredictions(path); });
  return 0;
}
