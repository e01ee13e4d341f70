// Hand files: URDF (urdfdom, then our MJCF conversion) and MJCF (our rewrite,
// then MuJoCo's compiler); the first byte picks which.
#include "assets/hand_model.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const auto path =
      gd::fuzz::WriteInput(data[0] % 2 ? "hand.urdf" : "hand.xml", data + 1, size - 1);
  gd::fuzz::Expecting([&] { gd::assets::LoadHand(path.string()); });
  return 0;
}
