#include "harness/demo_generation.h"

#include <fmt/format.h>

#include <fstream>

#include "assets/demo_bundle.h"
#include "assets/demo_import.h"
#include "assets/error.h"
#include "assets/io.h"
#include "assets/yaml_input.h"

namespace gd::harness {

DemoGenerationSpec ReadDemoGenerationSpec(const std::filesystem::path& path) {
  const std::string source = path.string();
  const YAML::Node root = assets::LoadYaml(assets::ReadFileBytes(path), source);
  if (!root.IsMap()) throw InputError(fmt::format("{}: expected a mapping at the top", source));
  assets::CheckYamlKeys(
      root, {"generator", "depth", "hands", "depth_units", "verifier", "max_tries", "key_frames"},
      source, "");
  if (!root["generator"]) throw InputError(fmt::format("{}: key 'generator': missing", source));
  DemoGenerationSpec spec;
  spec.generator = ParseProviderSpec(root["generator"], source, "generator");
  if (root["verifier"]) spec.verifier = ParseProviderSpec(root["verifier"], source, "verifier");
  if (root["depth"]) spec.depth = ParseProviderSpec(root["depth"], source, "depth");
  if (root["hands"]) spec.hands = ParseProviderSpec(root["hands"], source, "hands");
  if (root["depth_units"]) {
    spec.depth_units = assets::YamlAs<std::string>(root["depth_units"], source, "depth_units",
                                                   "relative-disparity or metres");
    if (spec.depth_units != "relative-disparity" && spec.depth_units != "metres") {
      assets::FailAtKey(
          source, root["depth_units"], "depth_units",
          fmt::format("expected relative-disparity or metres, found '{}'", spec.depth_units));
    }
  }
  if (spec.depth && !spec.hands) {
    throw InputError(
        fmt::format("{}: key 'depth': needs 'hands' (the steps are imported together)", source));
  }
  if (root["max_tries"])
    spec.max_tries = assets::YamlNumberIn(root["max_tries"], source, "max_tries", 1, 100);
  if (root["key_frames"])
    spec.key_frames = assets::YamlNumberIn(root["key_frames"], source, "key_frames", 1, 1000);
  return spec;
}

VerifiedResult GenerateDemo(const DemoGenerationSpec& spec, const DemoGenerationRequest& request,
                            const std::filesystem::path& cache_dir) {
  ProviderRunOptions generation;
  generation.cache_dir = cache_dir;
  generation.validate = [](const std::filesystem::path& out) {
    const assets::DemoCheckResult check = assets::CheckDemoBundle(out);
    return check.ok() ? std::string() : check.problems.front();
  };
  ProviderRunOptions verification;
  verification.cache_dir = cache_dir;
  verification.validate = [](const std::filesystem::path& out) -> std::string {
    try {
      const nlohmann::json verdict =
          nlohmann::json::parse(assets::ReadFileBytes(out / "verdict.json"));
      if (!verdict.contains("accepted") || !verdict["accepted"].is_boolean())
        return "verdict.json: key 'accepted': expected true or false";
      return "";
    } catch (const std::exception& e) {
      return fmt::format("verdict.json: {}", e.what());
    }
  };
  if (spec.hands) {
    generation.validate = [](const std::filesystem::path& out) -> std::string {
      std::error_code ec;
      if (!std::filesystem::is_directory(out / "frames", ec)) return "no frames/ folder";
      try {
        const nlohmann::json doc =
            nlohmann::json::parse(assets::ReadFileBytes(out / "generation.json"));
        if (!doc.contains("grasp_frame") || !doc["grasp_frame"].is_number_integer())
          return "generation.json: key 'grasp_frame': expected an integer";
        for (const char* key : {"generator", "prompt"}) {
          if (doc.contains(key) && !doc[key].is_string())
            return fmt::format("generation.json: key '{}': expected a string, found {}", key,
                               doc[key].dump());
        }
      } catch (const std::exception& e) {
        return fmt::format("generation.json: {}", e.what());
      }
      return "";
    };
  }
  auto has_file = [](const char* what, auto&& wanted) {
    return [what, wanted](const std::filesystem::path& out) -> std::string {
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(out, ec))
        if (wanted(entry.path())) return "";
      return fmt::format("no {} in the output", what);
    };
  };
  ProviderRunOptions depth_run{cache_dir, has_file("depths.npz", [](const auto& p) {
                                 return p.filename() == "depths.npz";
                               })};
  ProviderRunOptions hands_run{
      cache_dir, has_file("per-frame .npz", [](const auto& p) { return p.extension() == ".npz"; })};
  // The models' outputs into a bundle beside the generator's; a failed step
  // is the try's failure, with that step's status and reason.
  auto import = [&](ProviderResult generated) {
    const nlohmann::json frames = {{"frames", (generated.out / "frames").string()}};
    std::optional<ProviderResult> depth;
    if (spec.depth) {
      depth = RunProvider(*spec.depth, frames, depth_run);
      if (!depth->ok()) return *depth;
    }
    const ProviderResult hands = RunProvider(*spec.hands, frames, hands_run);
    if (!hands.ok()) return hands;
    const std::filesystem::path bundle_dir = generated.dir / "bundle";
    try {
      const nlohmann::json doc =
          nlohmann::json::parse(assets::ReadFileBytes(generated.out / "generation.json"));
      assets::DemoImportRequest import_request;
      import_request.hamer_dir = hands.out;
      if (depth) import_request.depth = depth->out / "depths.npz";
      import_request.depth_units = spec.depth_units;
      import_request.frames_dir = generated.out / "frames";
      import_request.instruction = request.instruction;
      import_request.task = request.task;
      import_request.object = request.object;
      import_request.part = request.part;
      import_request.generator = doc.value("generator", spec.generator.name);
      import_request.prompt = doc.value("prompt", std::string());
      import_request.grasp_frame = doc["grasp_frame"].get<int>();
      const assets::DemoImportResult imported = assets::ImportDemo(import_request);
      std::filesystem::remove_all(bundle_dir);
      assets::WriteDemoBundle(bundle_dir, imported.bundle);
      if (imported.depth) assets::WriteDemoDepth(*imported.depth, bundle_dir);
      if (imported.frames) assets::WriteDemoRgb(*imported.frames, bundle_dir);
      const assets::DemoCheckResult check = assets::CheckDemoBundle(bundle_dir);
      if (!check.ok()) throw InputError(check.problems.front());
    } catch (const std::exception& e) {
      generated.status = ProviderStatus::kInvalidOutput;
      generated.reason = fmt::format("importing the models' outputs: {}", e.what());
      return generated;
    }
    generated.out = bundle_dir;
    return generated;
  };
  auto generate = [&](int attempt) {
    nlohmann::json generator_request = {{"object", request.object},
                                        {"task", request.task},
                                        {"part", request.part},
                                        {"instruction", request.instruction},
                                        {"attempt", attempt}};
    if (!request.observation.empty())
      generator_request["observation"] = request.observation.string();
    ProviderResult generated = RunProvider(spec.generator, generator_request, generation);
    return spec.hands && generated.ok() ? import(std::move(generated)) : generated;
  };
  auto verify = [&](const ProviderResult& generated) {
    if (!spec.verifier) return Verdict{true, "no verifier configured"};
    const assets::DemoBundle bundle = assets::ReadDemoBundle(generated.out);
    const ProviderResult verdict =
        RunProvider(*spec.verifier,
                    {{"bundle", generated.out.string()},
                     {"key_frames", UniformKeyFrames(bundle.frame_count, spec.key_frames)},
                     {"task", request.task},
                     {"part", request.part},
                     {"instruction", request.instruction}},
                    verification);
    if (!verdict.ok()) return Verdict{false, verdict.reason, true};
    const nlohmann::json doc =
        nlohmann::json::parse(assets::ReadFileBytes(verdict.out / "verdict.json"));
    return Verdict{doc["accepted"].get<bool>(), doc.value("reason", std::string())};
  };
  return GenerateVerified(generate, verify, spec.max_tries);
}

}  // namespace gd::harness
