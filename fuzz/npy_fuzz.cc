// NumPy .npy arrays (DexGraspNet records, TaskGrasp clouds, HaMeR and VDA dumps).
#include "assets/npy.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gd::fuzz::Expecting([&] { gd::assets::ParseNpy(gd::fuzz::Bytes(data, size), "input.npy"); });
  return 0;
}
