#pragma once

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "assets/demo_bundle.h"
#include "benchmarks/mini/mini_suite.h"
#include "harness/methods/graspdreamer.h"
#include "retarget/pipeline.h"

namespace gd::harness {

// One demonstration, ready for the pipeline: the bundle, its images as
// arrays, the task and its part (the observation is the trial's).
struct GraspDreamerDemo {
  assets::DemoBundle bundle;
  retarget::PipelineInput input;  // input.bundle points at `bundle`
  std::string label;              // the `demos` column: the profile, or the bundle's generator
  nlohmann::ordered_json source;  // where it came from (path, provider tries)
};

// Makes or reads the demonstration of `task` on `object` for the method's
// demo source, sample `seed_index`:
//  - synthetic: MakeSyntheticDemo with the profile and strength, seeded by
//    (object, task, seed_index), its frame 0 seen from `observation`'s
//    camera (the generator is conditioned on the observation image), the
//    model's object placed at p_WM and moved along its motion_W after the
//    grasp (20 frames) where that is not empty, the hand kept out of its
//    obstacles;
//  - folder: <dir>/<object code>/<task>/ (with seed_index > 0:
//    <dir>/<object>/<task>/<seed_index>/);
//  - providers: GenerateDemo with the file's providers, cached under
//    `provider_cache`, the generator given the observation (StoreObservation).
// Throws gd::InputError for a missing or broken bundle, ProviderFailure when
// generation fails or every try is rejected.
std::shared_ptr<const GraspDreamerDemo> LoadGraspDreamerDemo(
    const DemoSource& source, const DemoModel& model, const benchmarks::MiniTask& task,
    int seed_index, const assets::Observation& observation,
    const std::filesystem::path& provider_cache);

// The pipeline's options for the method's switches.
retarget::PipelineOptions PipelineOptionsOf(const PipelineSwitches& switches);

// The grasp type from the method's VLM provider (PipelineSwitches::
// grasp_type_provider). Throws ProviderFailure naming what went wrong.
retarget::GraspType AskGraspTypeProvider(const ProviderSpec& provider, const GraspDreamerDemo& demo,
                                         const std::filesystem::path& provider_cache);

// The task part's masks on the observation's views from the method's part
// segmenter (PipelineSwitches::part_segmenter), one request per view:
// {"observation": a capture folder of the view (mask.png the perception's
// object mask), "object": category, "task", "part", "instruction"}; it
// writes {out}/part_mask.png, 8-bit grey of the view's size, nonzero on the
// part. Throws ProviderFailure naming the view and what went wrong.
std::vector<std::vector<uint8_t>> AskPartSegmenter(const ProviderSpec& provider,
                                                   const assets::Observation& observation,
                                                   const GraspDreamerDemo& demo,
                                                   const std::filesystem::path& provider_cache);

// The stages' reports as JSON for a trial's details.
nlohmann::ordered_json StagesJson(const std::vector<retarget::StageReport>& stages);

}  // namespace gd::harness
