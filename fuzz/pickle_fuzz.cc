// Python pickles (DexGraspNet's object arrays, TaskGrasp's labels).
#include "assets/pickle.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gd::fuzz::Expecting([&] { gd::assets::Unpickle(gd::fuzz::Bytes(data, size), "input.pkl"); });
  return 0;
}
