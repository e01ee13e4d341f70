#include "harness/methods/graspdreamer_demo.h"

#include <fmt/format.h>

#include <fstream>

#include "assets/demo_images.h"
#include "assets/error.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/demo_generation.h"
#include "harness/observation.h"
#include "harness/provider.h"
#include "harness/suite.h"

namespace gd::harness {
namespace {

namespace fs = std::filesystem;

void FillInput(GraspDreamerDemo& demo, const benchmarks::MiniObject& object,
               const benchmarks::MiniTask& task, const assets::DemoImages& images) {
  retarget::PipelineInput& in = demo.input;
  in.bundle = &demo.bundle;
  const int w = demo.bundle.camera.width, h = demo.bundle.camera.height;
  for (const auto& d : images.depth) in.depth.push_back({w, h, d});
  for (const auto& m : images.hand_mask) in.hand_mask.push_back({w, h, m});
  for (const auto& m : images.object_mask) in.object_mask.push_back({w, h, m});
  in.task = task.task;
  in.part = task.part;
  in.object_category = object.category;
}

uint64_t DemoSeed(const std::string& object, const std::string& task, int seed_index) {
  return std::stoull(StableHash(fmt::format("demo|{}|{}|{}", object, task, seed_index)), nullptr,
                     16) >>
         16;
}

}  // namespace

std::shared_ptr<const GraspDreamerDemo> LoadGraspDreamerDemo(
    const DemoSource& source, const DemoModel& model, const benchmarks::MiniTask& task,
    int seed_index, const assets::Observation& observation, const fs::path& provider_cache) {
  const benchmarks::MiniObject& object = model.object;
  auto demo = std::make_shared<GraspDreamerDemo>();
  assets::DemoImages images;
  if (source.kind == "synthetic") {
    benchmarks::synthetic::SyntheticDemoOptions options;
    options.seed = DemoSeed(object.code, task.task, seed_index);
    options.corruption = {source.profile, source.strength};
    options.width = observation.camera.width;
    options.height = observation.camera.height;
    options.focal = observation.camera.fx;
    options.X_OC = Eigen::Translation3d(-model.p_WM) * observation.X_WC;
    // M is W moved by p_WM: displacements are the same.
    options.object_motion = model.motion_W;
    if (!model.motion_W.empty()) options.num_frames = options.grasp_frame + 1 + 20;
    for (assets::TriangleMesh obstacle : model.obstacles_W) {
      obstacle.vertices.colwise() -= model.p_WM;
      options.obstacles.push_back(std::move(obstacle));
    }
    benchmarks::synthetic::SyntheticDemo synthetic =
        benchmarks::synthetic::MakeSyntheticDemo(object, task, options);
    demo->bundle = std::move(synthetic.bundle);
    images.width = demo->bundle.camera.width;
    images.height = demo->bundle.camera.height;
    for (const render::RaycastImage& image : synthetic.images) {
      images.depth.push_back(image.depth);
      std::vector<uint8_t> hand(image.label.size()), on_object(image.label.size());
      for (size_t i = 0; i < image.label.size(); ++i) {
        hand[i] = image.label[i] == benchmarks::synthetic::kSyntheticHandLabel;
        on_object[i] =
            image.label[i] > 0 && image.label[i] < benchmarks::synthetic::kSyntheticHandLabel;
      }
      images.hand_mask.push_back(std::move(hand));
      images.object_mask.push_back(std::move(on_object));
    }
    demo->label = source.profile;
    demo->source = {{"kind", "synthetic"},
                    {"profile", source.profile},
                    {"strength", source.strength},
                    {"seed", options.seed},
                    {"hallucinated", synthetic.truth.hallucinated}};
  } else {
    fs::path dir;
    if (source.kind == "folder") {
      dir = source.path / object.code / task.task;
      if (seed_index > 0) dir /= std::to_string(seed_index);
      demo->source = {{"kind", "folder"}, {"path", dir.string()}};
    } else {
      const DemoGenerationSpec spec = ReadDemoGenerationSpec(source.path);
      const VerifiedResult generated =
          GenerateDemo(spec,
                       {object.code, task.task, task.part, task.instruction,
                        StoreObservation(observation, provider_cache)},
                       provider_cache);
      nlohmann::ordered_json tries = nlohmann::ordered_json::array();
      for (const VerificationTry& t : generated.tries) {
        tries.push_back({{"attempt", t.attempt},
                         {"generation", t.generation.reason},
                         {"cached", t.generation.cached},
                         {"accepted", t.verdict.accepted},
                         {"verdict", t.verdict.reason}});
      }
      if (!generated.accepted()) {
        std::string tail;
        if (!generated.tries.empty()) tail = generated.tries.back().generation.stderr_tail;
        throw ProviderFailure(fmt::format("demo generation {}: {}{}", ToString(generated.outcome),
                                          generated.reason,
                                          tail.empty() ? "" : "; stderr: " + tail));
      }
      dir = generated.out();
      demo->source = {{"kind", "providers"},
                      {"file", source.path.string()},
                      {"bundle", dir.string()},
                      {"tries", tries}};
    }
    const assets::DemoCheckResult check = assets::CheckDemoBundle(dir);
    if (!check.ok()) throw InputError(check.problems.front());
    demo->bundle = assets::ReadDemoBundle(dir);
    images = assets::ReadDemoImages(dir, demo->bundle);
    demo->label = demo->bundle.generator;
  }
  FillInput(*demo, object, task, images);
  return demo;
}

retarget::PipelineOptions PipelineOptionsOf(const PipelineSwitches& switches) {
  retarget::PipelineOptions options;
  options.hand_opt = switches.hand_opt;
  options.object_geometry = switches.object_geometry;
  options.part_source = switches.part_source;
  options.registration_source = switches.registration;
  options.taxonomy = switches.taxonomy;
  options.contact = switches.contact;
  return options;
}

retarget::GraspType AskGraspTypeProvider(const ProviderSpec& provider, const GraspDreamerDemo& demo,
                                         const fs::path& provider_cache) {
  nlohmann::json types = nlohmann::json::array();
  for (const retarget::GraspTypeInfo& info : retarget::AllGraspTypes()) types.push_back(info.name);
  const nlohmann::json request = {{"task", demo.input.task},
                                  {"object", demo.input.object_category},
                                  {"part", demo.input.part},
                                  {"instruction", demo.bundle.instruction},
                                  {"types", types}};
  ProviderRunOptions options;
  options.cache_dir = provider_cache;
  options.validate = [](const fs::path& out) -> std::string {
    std::ifstream file(out / "grasp_type.json");
    if (!file) return "no grasp_type.json in its output";
    const nlohmann::json doc = nlohmann::json::parse(file, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("type") || !doc["type"].is_string())
      return "grasp_type.json is not {\"type\": \"<name>\"}";
    try {
      retarget::ParseGraspType(doc["type"].get<std::string>(), "grasp_type.json");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const ProviderResult result = RunProvider(provider, request, options);
  if (!result.ok()) {
    throw ProviderFailure(
        fmt::format("grasp-type provider: {}{}", result.reason,
                    result.stderr_tail.empty() ? "" : "; stderr: " + result.stderr_tail));
  }
  std::ifstream file(result.out / "grasp_type.json");
  return retarget::ParseGraspType(nlohmann::json::parse(file)["type"].get<std::string>(),
                                  (result.out / "grasp_type.json").string());
}

std::vector<std::vector<uint8_t>> AskPartSegmenter(const ProviderSpec& provider,
                                                   const assets::Observation& observation,
                                                   const GraspDreamerDemo& demo,
                                                   const fs::path& provider_cache) {
  std::vector<assets::Observation> views;
  for (const assets::Observation* view : observation.Views()) {
    views.push_back(*view);
    views.back().other_views.clear();
  }
  return AskMaskPerView(provider, "part segmenter", views,
                        {{"object", demo.input.object_category},
                         {"task", demo.input.task},
                         {"part", demo.input.part},
                         {"instruction", demo.bundle.instruction}},
                        "part_mask.png", provider_cache);
}

nlohmann::ordered_json StagesJson(const std::vector<retarget::StageReport>& stages) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const retarget::StageReport& stage : stages) {
    nlohmann::ordered_json values = nlohmann::ordered_json::object();
    for (const auto& [key, value] : stage.values) values[key] = value;
    out.push_back({{"stage", stage.name},
                   {"ran", stage.ran},
                   {"note", stage.note},
                   {"values", values},
                   {"seconds", stage.seconds}});
  }
  return out;
}

}  // namespace gd::harness
