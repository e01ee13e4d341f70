// DexGraspNet record files (`dataset/<code>.npy`: an object array of pickled
// dicts) through the dataset's loader, down to each record's parse.
#include "assets/dexgraspnet.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto root = gd::fuzz::Scratch() / "dexgraspnet";
  std::filesystem::create_directories(root / "meshdata");
  std::filesystem::create_directories(root / "dataset");
  gd::fuzz::WriteInput("dexgraspnet/dataset/fuzz.npy", data, size);
  gd::fuzz::Expecting([&] { gd::assets::DexGraspNetDataset(root).LoadGrasps("fuzz"); });
  return 0;
}
