// An object folder's own metadata (first byte picks): its Inertia.yaml, or
// the header of its PLY mesh (the length unit it states).
#include "assets/object_set.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  if (data[0] % 2) {
    const auto path = gd::fuzz::WriteInput("Inertia.yaml", data + 1, size - 1);
    gd::fuzz::Expecting([&] { gd::assets::ReadInertiaYaml(path); });
  } else {
    const auto path = gd::fuzz::WriteInput("mesh.ply", data + 1, size - 1);
    gd::fuzz::Expecting([&] { gd::assets::PlyHeaderLengthUnit(path, nullptr); });
  }
  return 0;
}
