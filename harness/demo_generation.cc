#include "harness/demo_generation.h"

#include <fmt/format.h>

#include <fstream>

#include "assets/demo_bundle.h"
#include "assets/error.h"
#include "assets/io.h"

namespace gd::harness {

DemoGenerationSpec ReadDemoGenerationSpec(const std::filesystem::path& path) {
  const std::string source = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(assets::ReadFileBytes(path));
  } catch (const YAML::Exception& e) {
    throw InputError(
        fmt::format("{}: line {}: malformed YAML: {}", source, e.mark.line + 1, e.msg));
  }
  if (!root.IsMap()) throw InputError(fmt::format("{}: expected a mapping at the top", source));
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (key != "generator" && key != "verifier" && key != "max_tries" && key != "key_frames") {
      throw InputError(fmt::format(
          "{}: line {}: key '{}': unknown key (known: generator, verifier, max_tries, key_frames)",
          source, entry.first.Mark().line + 1, key));
    }
  }
  if (!root["generator"]) throw InputError(fmt::format("{}: key 'generator': missing", source));
  DemoGenerationSpec spec;
  spec.generator = ParseProviderSpec(root["generator"], source, "generator");
  if (root["verifier"]) spec.verifier = ParseProviderSpec(root["verifier"], source, "verifier");
  auto positive = [&](const char* key, int& field) {
    if (!root[key]) return;
    try {
      field = root[key].as<int>();
    } catch (const YAML::Exception&) {
      field = 0;
    }
    if (field < 1) {
      throw InputError(fmt::format("{}: line {}: key '{}': expected an integer >= 1, found '{}'",
                                   source, root[key].Mark().line + 1, key, YAML::Dump(root[key])));
    }
  };
  positive("max_tries", spec.max_tries);
  positive("key_frames", spec.key_frames);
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
  auto generate = [&](int attempt) {
    return RunProvider(spec.generator,
                       {{"object", request.object},
                        {"task", request.task},
                        {"part", request.part},
                        {"instruction", request.instruction},
                        {"attempt", attempt}},
                       generation);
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
