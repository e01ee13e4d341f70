// Part-region files (YAML), as `assets label-parts` and benchmarks read them.
#include "assets/part_regions.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  gd::fuzz::Expecting([&] {
    gd::assets::ParsePartRegions(std::string(gd::fuzz::Bytes(data, size)), "regions.yaml");
  });
  return 0;
}
