// Other methods' grasps for the `imported` method: our JSONL, and the
// published formats `gdbench import-grasps` converts (assets/grasp_formats.h).
// The first byte picks: 0 our JSONL, then the formats in GraspFormats()
// order but unidexgrasp (a zip, npz_fuzz's): dexgys, dexdiffuser,
// dexgraspnet, graspmolmo, gcngrasp (with a fixed split file).
#include <fstream>

#include "assets/grasp_formats.h"
#include "assets/imported_grasps.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* const kFormats[] = {"",           "dexgys",  "dexdiffuser", "dexgraspnet",
                                         "graspmolmo", "gcngrasp"};
  const char* format = kFormats[data[0] % 6];
  const auto path = gd::fuzz::WriteInput("grasps.in", data + 1, size - 1);
  gd::assets::GraspFormatOptions options;
  options.objects = gd::fuzz::Scratch() / "objects";
  options.split = gd::fuzz::Scratch() / "split.txt";
  static const bool made =
      [&] {
        std::filesystem::create_directories(options.objects);
        std::ofstream(options.split)
            << "003_pan-4-pour:1\n003_pan-9-pour:-1\n124_paint_roller-0-paint:1\n";
        return true;
      }();
  (void)made;
  gd::fuzz::Expecting([&] {
    if (*format == 0)
      gd::assets::ReadImportedGrasps(path);
    else
      gd::assets::FindGraspFormat(format).read(path, options);
  });
  return 0;
}
