#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "harness/provider.h"

namespace gd::harness {

// Fresh demonstrations through user-configured providers (provider.h): a
// generator that writes a demo bundle into its `{out}` and, optionally, a
// verifier that looks at it and writes `{out}/verdict.json`
// ({"accepted": bool, "reason": "..."}); regenerated until accepted, at most
// max_tries times (the paper's closed loop). From a YAML file:
//
//   generator: {command: [...], timeout_s: 900, retries: 1}
//   verifier: {command: "my_vlm_check {request} {out}"}   # optional
//   max_tries: 3
//   key_frames: 4
//
// The generator's request: {"object", "task", "part", "instruction",
// "attempt", "observation"}: "observation" is a capture folder
// (assets/observation.h: rgb.png, depth.png, mask.png, observation.json) of
// what the robot's camera sees, the image the video is conditioned on, so
// frame 0 of the video should show that view (the pipeline registers the
// demonstration to it); its output must pass CheckDemoBundle (else it is
// invalid and retried). The verifier's request: {"bundle": path, "key_frames": [frame
// indices, uniform over the bundle], "task", "part", "instruction"}.
//
// With `hands` (a hand estimator) the steps are the neural models' own: the
// generator writes the video as `{out}/frames/*.png` plus
// `{out}/generation.json` ({"generator": name, "prompt": text, "grasp_frame":
// N}); `depth` (optional) and `hands` get {"frames": path} and write
// `{out}/depths.npz` (Video-Depth-Anything's, in `depth_units`) and HaMeR's
// per-frame `{out}/00000.npz`, ...; the three are imported into a bundle
// (assets/demo_import.h) beside the generator's output, which is what the
// verifier sees and the loop returns.
struct DemoGenerationSpec {
  ProviderSpec generator;
  std::optional<ProviderSpec> depth;
  std::optional<ProviderSpec> hands;
  std::string depth_units = "relative-disparity";
  std::optional<ProviderSpec> verifier;
  int max_tries = 3;
  int key_frames = 4;
};

// Throws gd::InputError naming the file, line and key.
DemoGenerationSpec ReadDemoGenerationSpec(const std::filesystem::path& path);

struct DemoGenerationRequest {
  std::string object, task, part, instruction;
  std::filesystem::path observation;  // StoreObservation's folder; empty: none
};

// Runs the loop with providers cached under `cache_dir`; never throws for
// what a provider does (see VerifiedResult::outcome and reason).
VerifiedResult GenerateDemo(const DemoGenerationSpec& spec, const DemoGenerationRequest& request,
                            const std::filesystem::path& cache_dir);

}  // namespace gd::harness
