// Meshes through assimp: the first byte picks the format (OBJ, STL, PLY), the
// rest is the file.
#include "assets/mesh.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".obj", ".stl", ".ply"};
  const auto path =
      gd::fuzz::WriteInput(std::string("input") + kExtensions[data[0] % 3], data + 1, size - 1);
  gd::fuzz::Expecting([&] { gd::assets::ReadMeshGroups(path, {.time_limit_s = 0}); });
  return 0;
}
