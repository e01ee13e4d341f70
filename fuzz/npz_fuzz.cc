// NumPy .npz archives (demo bundles' frames.npz, HaMeR, Video-Depth-Anything).
#include "assets/npz.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = gd::fuzz::WriteInput("input.npz", data, size);
  gd::fuzz::Expecting([&] { gd::assets::ReadNpz(path); });
  return 0;
}
