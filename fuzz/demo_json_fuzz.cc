// A demonstration bundle's demo.json (and, past it, the missing frames.npz).
#include "assets/demo_bundle.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto dir = gd::fuzz::Scratch() / "bundle";
  std::filesystem::create_directories(dir);
  gd::fuzz::WriteInput("bundle/demo.json", data, size);
  gd::fuzz::Expecting([&] { gd::assets::ReadDemoBundle(dir); });
  return 0;
}
