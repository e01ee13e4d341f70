// Another method's grasps for the `imported` method (our JSONL: pose, joints,
// score, seed per object, task and hand).
#include "assets/imported_grasps.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gd::fuzz::WriteInput("grasps.jsonl", data, size);
  gd::fuzz::Expecting([&] { gd::assets::ReadImportedGrasps(path); });
  return 0;
}
