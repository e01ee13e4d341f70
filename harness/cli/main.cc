// gdbench: the one command line of GraspDreamer Bench (see shared design).
// Exit codes: 0 success, 1 a failed run (or a check that found problems),
// 2 bad usage or input.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <csignal>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "assets/demo_bundle.h"
#include "assets/demo_import.h"
#include "assets/dexmv_import.h"
#include "assets/error.h"
#include "assets/grasp_formats.h"
#include "assets/imported_grasps.h"
#include "assets/io.h"
#include "assets/mesh.h"
#include "assets/npy.h"
#include "assets/object_set.h"
#include "assets/part_labels.h"
#include "assets/part_regions.h"
#include "assets/yaml_input.h"
#include "benchmarks/mini/mini_suite.h"
#include "benchmarks/synthetic/synthetic_demo.h"
#include "harness/cli/survey_command.h"
#include "harness/demo_generation.h"
#include "harness/inspect.h"
#include "harness/nightly.h"
#include "harness/part_figure.h"
#include "harness/policy_export.h"
#include "harness/registry.h"
#include "harness/runner.h"
#include "harness/slurm.h"
#include "harness/stop.h"
#include "harness/suite.h"
#include "harness/taskgrasp_eval.h"
#include "harness/trial_render.h"
#include "render/raycast.h"
#include "results/dashboard.h"
#include "results/error.h"
#include "results/paired.h"
#include "results/paper_tables.h"
#include "results/run_dir.h"
#include "results/run_store.h"
#include "results/sheets.h"
#include "results/tables.h"

namespace {

constexpr int kExitFailedRun = 1;
constexpr int kExitBadInput = 2;

namespace fs = std::filesystem;

// SIGINT and SIGTERM ask the run to stop (harness/stop.h): it discards the
// trials in flight, kills provider processes, keeps the store and exits
// 128 + the signal. A second signal ends the process at once.
void OnStopSignal(int signal) {
  if (gd::harness::StopRequested()) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  gd::harness::RequestStop(signal);
}

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// "I/N", each a whole decimal number: "0/2/3" and "1x/2" are refused.
void ParseShard(const std::string& text, gd::harness::RunOptions& options) {
  const size_t slash = text.find('/');
  auto whole = [&](size_t begin, size_t end, int& value) {
    if (begin >= end) return false;
    const auto [ptr, ec] = std::from_chars(text.data() + begin, text.data() + end, value);
    return ec == std::errc() && ptr == text.data() + end;
  };
  if (slash == std::string::npos || !whole(0, slash, options.shard_index) ||
      !whole(slash + 1, text.size(), options.shard_count)) {
    throw gd::InputError(fmt::format("--shard: expected I/N (e.g. 0/4), found '{}'", text));
  }
}

gd::results::TableColumns ColumnsOf(const std::string& text) {
  return text == "hand" ? gd::results::TableColumns::kByHand : gd::results::TableColumns::kBySplit;
}

int Run(const gd::harness::Suite& suite, gd::harness::RunOptions options,
        const std::string& columns) {
  for (const std::string& note : suite.notes) std::cerr << "gdbench: note: " << note << "\n";
  const gd::harness::RunReport report = gd::harness::RunSuite(suite, options);
  std::cout << gd::results::FormatTable(report.summary, gd::results::TableFormat::kMarkdown,
                                        ColumnsOf(columns));
  if (!report.ablation_table.empty())
    std::cout << "\nAblations, paired against the full pipeline:\n\n" << report.ablation_table;
  std::cerr << fmt::format(
      "gdbench: {} trials in the suite, {} in this shard, {} already done, {} run ({} errors) in "
      "{:.1f} s; results in {}\n",
      report.trials_in_suite, report.trials_in_shard, report.already_done, report.ran,
      report.errors, report.seconds, options.out.string());
  return 0;
}

// `nightly`: the run, its place in the history and its comparison with the
// last comparable night; exit 3 on a significant regression.
int Nightly(const gd::harness::Suite& suite, const gd::harness::NightlyOptions& options,
            const std::string& columns) {
  for (const std::string& note : suite.notes) std::cerr << "gdbench: note: " << note << "\n";
  const gd::harness::NightlyResult result = gd::harness::RunNightly(suite, options);
  std::cout << gd::results::FormatTable(result.report.summary, gd::results::TableFormat::kMarkdown,
                                        ColumnsOf(columns));
  if (result.previous) {
    std::cout << fmt::format("\nAgainst night {} ({}, git {}):\n\n", result.previous->id,
                             result.previous->recorded_at, result.previous->git)
              << gd::results::FormatRunComparison(result.comparisons, options.alpha);
  }
  std::cerr << fmt::format(
      "gdbench: night {} of {} recorded ({} run, {} errors, {:.1f} s); {}\n", result.night.id,
      options.history.string(), result.report.ran, result.report.errors, result.report.seconds,
      result.previous ? fmt::format("{} group(s) compared with night {}, {} significant "
                                    "regression(s) at p < {}",
                                    result.comparisons.size(), result.previous->id,
                                    result.night.regressions, options.alpha)
                      : "not compared: " + result.not_compared);
  return result.night.regressions > 0 ? 3 : 0;
}

// `assets label-parts`: labels an object's pieces, faces or points by a
// regions file, writes parts.json and prints how many elements each part got.
void LabelParts(const fs::path& regions_path, const fs::path& object, const std::string& per,
                fs::path out) {
  const gd::assets::PartRegions regions = gd::assets::ReadPartRegions(regions_path);
  std::error_code ec;
  const bool is_scan_folder = fs::is_directory(object, ec);
  const fs::path file = is_scan_folder ? object / "fused_pc_clean.npy" : object;
  const bool is_cloud = file.extension() == ".npy";
  if (is_cloud != (per == "point")) {
    throw gd::InputError(fmt::format(
        "{}: --per {} needs {}, found {}", object.string(), per,
        per == "point" ? "a point cloud (a TaskGrasp scan)" : "a mesh",
        is_cloud ? "a point cloud (use --per point)" : "a mesh (use --per piece or face)"));
  }
  gd::assets::PartLabels labels;
  if (is_cloud) {
    const gd::assets::NdArray array = gd::assets::ReadNpy(file);
    if (array.IsObject() || array.shape.size() != 2 || array.shape[1] != 6 || array.shape[0] < 1) {
      throw gd::InputError(fmt::format("{}: expected a numeric (N, 6) array, N ≥ 1, found {} {}",
                                       file.string(), array.dtype, array.ShapeString()));
    }
    const std::vector<double> values = array.ToDoubles();
    const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>> rows(values.data(), 6,
                                                                          array.shape[0]);
    // The frame TaskGraspDataset::LoadCloud centres the scan in, which the
    // regions are written in.
    const Eigen::Matrix3Xd p_O = rows.topRows<3>().colwise() - rows.topRows<3>().rowwise().mean();
    labels.labels = gd::assets::LabelPoints(regions, p_O);
  } else {
    const std::vector<gd::assets::TriangleMesh> pieces = gd::assets::ReadMeshGroups(file);
    labels.labels = per == "face" ? gd::assets::LabelMeshFaces(regions, pieces)
                                  : gd::assets::LabelMeshPieces(regions, pieces);
  }
  labels.parts = regions.PartNames();
  if (out.empty()) out = file.parent_path() / "parts.json";
  gd::assets::WritePartLabels(out, labels, per);

  std::map<std::string, size_t> counts;
  for (const std::string& label : labels.labels) ++counts[label];
  std::cout << fmt::format("{} {}s of {} by {}:\n", labels.labels.size(), per, file.string(),
                           regions_path.string());
  for (const std::string& part : labels.parts) {
    std::cout << fmt::format("  {:<16} {:>8}  {:5.1f} %\n", part, counts[part],
                             100.0 * counts[part] / std::max<size_t>(1, labels.labels.size()));
  }
  std::cerr << fmt::format("wrote {}\n", out.string());
}

// `assets render-parts`: a review figure per object, and a line each; ROOT
// is a DexGraspNet tree or a folder of objects (assets/object_set.h).
void RenderParts(const fs::path& root, const fs::path& annotations, const std::string& only,
                 const fs::path& out) {
  std::error_code ec;
  const bool dexgraspnet = fs::is_directory(root / "meshdata", ec);
  std::optional<gd::assets::DexGraspNetDataset> dataset;
  std::optional<gd::assets::ObjectSet> set;
  if (dexgraspnet) {
    dataset.emplace(root, annotations);
  } else {
    set.emplace(root, annotations);
  }
  std::vector<std::string> codes = dexgraspnet ? dataset->ObjectCodes() : set->ObjectCodes();
  if (!only.empty()) {
    if (std::find(codes.begin(), codes.end(), only) == codes.end())
      throw gd::InputError(fmt::format("{}: no object '{}'", root.string(), only));
    codes = {only};
  }
  auto load = [&](const std::string& code) {
    if (dexgraspnet) return dataset->LoadObject(code);
    const gd::assets::RealObject real = set->LoadObject(code);
    gd::assets::DexGraspNetObject object;
    object.code = code;
    object.pieces = real.pieces;
    object.piece_labels = real.piece_labels;
    object.part_names = real.part_names;
    object.tasks = real.tasks;
    return object;
  };
  fs::create_directories(out, ec);
  if (ec) throw gd::InputError(fmt::format("{}: cannot create: {}", out.string(), ec.message()));
  for (const std::string& code : codes) {
    const gd::harness::PartFigure figure = gd::harness::RenderPartFigure(load(code));
    std::string name = code;
    std::replace(name.begin(), name.end(), '/', '-');
    std::replace(name.begin(), name.end(), ' ', '_');
    const fs::path file = out / (name + ".png");
    gd::render::WriteRgbPng(file, figure.image);
    std::vector<std::string> parts;
    for (const auto& [part, colour] : figure.legend)
      parts.push_back(fmt::format("{} #{:02x}{:02x}{:02x}", part, colour[0], colour[1], colour[2]));
    std::cout << fmt::format("{}: {}\n", file.string(), fmt::join(parts, ", "));
  }
}

// `export-plans`: every trial of the run with an executed grasp, one line each.
int ExportPlans(const fs::path& dir, const fs::path& out, const std::string& method,
                const std::string& variant) {
  std::string text;
  int lines = 0;
  // (object, task, hand, seed) -> the trial exported for it: two would make the import ambiguous.
  std::map<std::string, std::string> exported;
  for (const gd::results::TrialRecord& r : gd::results::OpenRun(dir).LoadAll()) {
    if ((!method.empty() && r.method != method) || (!variant.empty() && r.variant != variant) ||
        r.details_json.empty())
      continue;
    auto fail = [&](const std::string& what) {
      throw gd::InputError(
          fmt::format("{}: trial {}: details: {}", dir.string(), r.trial_id, what));
    };
    nlohmann::json details;
    try {
      details = nlohmann::json::parse(r.details_json);
    } catch (const nlohmann::json::exception& e) {
      fail(e.what());
    }
    if (!details.is_object() || !details.contains("grasp_W")) continue;
    const nlohmann::json& grasp = details["grasp_W"];
    const nlohmann::json pose =
        grasp.is_object() && grasp.contains("pose") ? grasp["pose"] : nlohmann::json();
    if (!pose.is_array() || pose.size() != 7 ||
        !std::all_of(pose.begin(), pose.end(),
                     [](const nlohmann::json& v) { return v.is_number(); }))
      fail("grasp_W.pose: expected 7 numbers");
    if (!grasp.contains("joints") || !grasp["joints"].is_object())
      fail("grasp_W.joints: expected an object");
    gd::assets::ImportedGrasp g;
    g.object = r.object;
    g.task = r.task;
    g.hand = r.hand;
    g.X_OR.translation() << pose[0].get<double>(), pose[1].get<double>(), pose[2].get<double>();
    g.X_OR.linear() = Eigen::Quaterniond(pose[3].get<double>(), pose[4].get<double>(),
                                         pose[5].get<double>(), pose[6].get<double>())
                          .normalized()
                          .toRotationMatrix();
    for (const auto& [name, value] : grasp["joints"].items()) {
      if (!value.is_number()) fail("grasp_W.joints." + name + ": expected a number");
      g.joints.emplace_back(name, value.get<double>());
    }
    if (details.contains("seed_index") && details["seed_index"].is_number_integer())
      g.seed_index = details["seed_index"].get<int>();
    const std::string key =
        fmt::format("{}|{}|{}|{}", g.object, g.task, g.hand, g.seed_index.value_or(0));
    if (const auto [it, added] = exported.emplace(key, r.trial_id); !added) {
      throw gd::InputError(fmt::format(
          "{}: trials {} and {} are both for object '{}', task '{}', hand '{}': choose one row "
          "with --method and --variant",
          dir.string(), it->second, r.trial_id, g.object, g.task, g.hand));
    }
    text += gd::assets::ImportedGraspLine(g) + "\n";
    ++lines;
  }
  if (lines == 0) {
    throw gd::InputError(fmt::format("{}: no trial{}{} has an executed grasp to export",
                                     dir.string(), method.empty() ? "" : " of method " + method,
                                     variant.empty() ? "" : ", variant " + variant));
  }
  std::ofstream file(out);
  if (!(file << text) || !file.flush())
    throw std::runtime_error(fmt::format("{}: cannot be written", out.string()));
  std::cerr << fmt::format("wrote {} grasps to {}\n", lines, out.string());
  return 0;
}

// `import-grasps`: another method's published output as imported-grasp JSONL.
int ImportGrasps(const std::string& format_name, const fs::path& file, const fs::path& out,
                 const gd::assets::GraspFormatOptions& options) {
  const gd::assets::GraspFormat& format = gd::assets::FindGraspFormat(format_name);
  const gd::assets::GraspFormatResult result = format.read(file, options);
  if (result.grasps.empty())
    throw gd::InputError(fmt::format("{}: holds no grasp to import", file.string()));
  std::string text;
  for (const gd::assets::ImportedGrasp& grasp : result.grasps)
    text += gd::assets::ImportedGraspLine(grasp) + "\n";
  std::ofstream stream(out);
  if (!(stream << text) || !stream.flush())
    throw std::runtime_error(fmt::format("{}: cannot be written", out.string()));
  for (const std::string& skipped : result.skipped) std::cerr << "skipped " << skipped << "\n";
  std::cerr << fmt::format(
      "wrote {} grasps from {} ({}) to {}{}\n", result.grasps.size(), file.string(), format.name,
      out.string(),
      result.skipped.empty() ? "" : fmt::format("; {} records skipped", result.skipped.size()));
  return 0;
}

// `report --layout`: the trials and ratings of the run, the category map from
// its config.resolved.yaml.
std::string PaperTable(const fs::path& dir, const std::string& layout, const std::string& format,
                       bool show_n, bool show_interval, const std::vector<std::string>& figures) {
  gd::results::PaperTableOptions options;
  options.layout = gd::results::ParsePaperLayout(layout);
  options.format = gd::results::ParseTableFormat(format);
  if (options.format != gd::results::TableFormat::kMarkdown &&
      options.format != gd::results::TableFormat::kLatex) {
    throw gd::InputError(
        fmt::format("--layout {}: --format must be md or tex, found {}", layout, format));
  }
  options.show_n = show_n;
  options.show_interval = show_interval;
  const fs::path config = dir / "config.resolved.yaml";
  std::error_code ec;
  if (fs::is_regular_file(config, ec)) {
    const YAML::Node root =
        gd::assets::LoadYaml(gd::assets::ReadFileBytes(config), config.string());
    for (const auto& entry : root["categories"]) {
      options.categories.emplace_back(entry.first.as<std::string>(),
                                      entry.second.as<std::vector<std::string>>());
    }
  }
  const gd::results::RunStore store = gd::results::OpenRun(dir);
  const std::vector<gd::results::TrialRecord> records = store.LoadAll();
  const std::vector<gd::results::Rating> ratings = store.LoadRatings();
  for (const std::string& figure : figures) {
    gd::results::WritePaperFigure(records, ratings, options, figure);
    std::cerr << fmt::format("wrote {}\n", figure);
  }
  return gd::results::FormatPaperTable(records, ratings, options);
}

// `demo check`: every problem on its own line, or one line saying what the
// sound bundle holds.
int CheckDemo(const fs::path& dir);

// `demo synth`: one bundle into DIR when --object and --task name one pair,
// else DIR/<object>-<task>/ for every matching pair of the mini suite.
int SynthesizeDemos(const std::string& object_code, const std::string& task_name,
                    const gd::benchmarks::synthetic::SyntheticDemoOptions& options,
                    const fs::path& out) {
  const bool one = !object_code.empty() && !task_name.empty();
  int written = 0;
  for (const gd::benchmarks::MiniObject& object : gd::benchmarks::BuildMiniObjects()) {
    if (!object_code.empty() && object.code != object_code) continue;
    for (const gd::benchmarks::MiniTask& task : object.tasks) {
      if (!task_name.empty() && task.task != task_name) continue;
      const fs::path dir = one ? out : out / fmt::format("{}-{}", object.code, task.task);
      const auto demo = gd::benchmarks::synthetic::MakeSyntheticDemo(object, task, options);
      gd::benchmarks::synthetic::WriteSyntheticDemo(dir, demo);
      std::cerr << fmt::format("gdbench: {}: {} frames, {} grasp of the {}{}\n", dir.string(),
                               demo.bundle.frame_count, ToString(demo.truth.grasp_type),
                               demo.truth.grasped_part,
                               demo.truth.hallucinated ? " (hallucinated)" : "");
      ++written;
    }
  }
  if (written == 0) {
    throw gd::InputError(
        fmt::format("demo synth: no mini object '{}' with task '{}' (see gdbench assets make-mini)",
                    object_code.empty() ? "*" : object_code, task_name.empty() ? "*" : task_name));
  }
  return 0;
}

// `demo import`: a bundle from HaMeR outputs, depth and frames on disk.
int ImportDemoBundle(const gd::assets::DemoImportRequest& request, const fs::path& out) {
  const gd::assets::DemoImportResult result = gd::assets::ImportDemo(request);
  gd::assets::WriteDemoBundle(out, result.bundle);
  if (result.depth) gd::assets::WriteDemoDepth(*result.depth, out);
  if (result.frames) gd::assets::WriteDemoRgb(*result.frames, out);
  for (const std::string& note : result.notes) std::cerr << "gdbench: note: " << note << "\n";
  return CheckDemo(out);
}

// `demo generate`: the providers' closed loop; the accepted bundle is copied to `out`.
int GenerateDemoBundle(const fs::path& spec_path, gd::harness::DemoGenerationRequest request,
                       const fs::path& cache, const fs::path& out) {
  for (const gd::benchmarks::MiniObject& object : gd::benchmarks::BuildMiniObjects()) {
    for (const gd::benchmarks::MiniTask& task : object.tasks) {
      if (object.code != request.object || task.task != request.task) continue;
      if (request.part.empty()) request.part = task.part;
      if (request.instruction.empty()) request.instruction = task.instruction;
    }
  }
  if (request.part.empty()) {
    throw gd::InputError(
        fmt::format("demo generate: --part is needed: '{}' / '{}' is not a mini suite task",
                    request.object, request.task));
  }
  const gd::harness::VerifiedResult result =
      gd::harness::GenerateDemo(gd::harness::ReadDemoGenerationSpec(spec_path), request, cache);
  for (const gd::harness::VerificationTry& t : result.tries) {
    std::cerr << fmt::format("gdbench: try {}: {}{}: {}\n", t.attempt,
                             gd::harness::ToString(t.generation.status),
                             t.generation.cached ? " (cached)" : "",
                             t.generation.ok() ? t.verdict.reason : t.generation.reason);
  }
  if (!result.accepted()) {
    std::cerr << fmt::format("gdbench: no accepted demonstration: {}\n", result.reason);
    return kExitFailedRun;
  }
  fs::remove_all(out);
  fs::create_directories(out.parent_path().empty() ? fs::path(".") : out.parent_path());
  fs::copy(result.out(), out, fs::copy_options::recursive);
  std::cout << fmt::format("{}: accepted after {} tr{}\n", out.string(), result.tries.size(),
                           result.tries.size() == 1 ? "y" : "ies");
  return 0;
}

int CheckDemo(const fs::path& dir) {
  const gd::assets::DemoCheckResult result = gd::assets::CheckDemoBundle(dir);
  if (!result.ok()) {
    for (const std::string& problem : result.problems) std::cout << problem << "\n";
    std::cerr << fmt::format("gdbench: {}: {} problem{}\n", dir.string(), result.problems.size(),
                             result.problems.size() == 1 ? "" : "s");
    return kExitFailedRun;
  }
  const gd::assets::DemoBundle bundle = gd::assets::ReadDemoBundle(dir);
  std::string holds =
      fmt::format("{} frames, generator {}, {} hand, grasp at frame {}", bundle.frame_count,
                  bundle.generator, bundle.hand_side, bundle.grasp_frame);
  if (bundle.frames[0].X_CO) holds += ", object poses";
  if (bundle.frames[0].mano) holds += ", MANO";
  if (bundle.has_rgb) holds += ", rgb";
  if (bundle.has_depth) {
    std::error_code ec;
    holds += fs::exists(dir / "depth.npz", ec) ? fmt::format(", depth.npz ({})", bundle.depth_units)
                                               : std::string(", depth PNGs (millimetres)");
  }
  if (bundle.has_hand_mask) holds += ", hand masks";
  if (bundle.has_object_mask) holds += ", object masks";
  std::cout << fmt::format("{}: ok ({})\n", dir.string(), holds);
  return 0;
}

// The registered methods and benchmark kinds, for `run --help`.
std::string KindsFooter() {
  std::string text = "Methods (docs/methods.md):\n";
  for (const std::string& name : gd::harness::MethodKindNames())
    text += fmt::format("  {:<24}{}\n", name, gd::harness::FindMethodKind(name)->summary);
  text += "Benchmarks (docs/benchmarks.md):\n";
  for (const std::string& name : gd::harness::BenchmarkKindNames())
    text += fmt::format("  {:<24}{}\n", name, gd::harness::FindBenchmarkKind(name)->summary);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"GraspDreamer Bench: simulation-first evaluation of functional robot grasping",
               "gdbench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gdbench 0.1.0");

  // An empty path would silently mean the current folder.
  const CLI::Validator non_empty(
      [](std::string& value) {
        return value.empty() ? std::string("an empty path") : std::string();
      },
      "NON-EMPTY");
  // Options shared by run and eval.
  gd::harness::RunOptions run_options;
  std::string shard = "0/1";
  std::string columns = "split";
  auto add_run_options = [&](CLI::App* command) {
    command->add_option("--out", run_options.out, "Output folder; re-running into it resumes")
        ->required()
        ->check(non_empty);
    command->add_option("--threads", run_options.threads, "Worker threads (one mjData each)")
        ->check(CLI::PositiveNumber);
    command->add_option("--shard", shard,
                        "Run the deterministic slice I of N (I/N), merge with `gdbench merge`");
    command->add_flag("!--no-progress", run_options.progress, "No progress lines on stderr");
    command
        ->add_option("--columns", columns,
                     "Table column groups: split (benchmark/split), or hand (the paper's "
                     "Tables I and II)")
        ->check(CLI::IsMember({"split", "hand"}));
  };

  CLI::App* run = app.add_subcommand(
      "run", "Run a suite (YAML); key=value overrides any config key by dotted path");
  std::string suite_path;
  std::vector<std::string> overrides;
  run->add_option("SUITE", suite_path, "Suite file, e.g. benchmarks/mini.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("OVERRIDES", overrides,
                  "key.path=value, e.g. protocol.test_time=1 hands.0.kp=10");
  add_run_options(run);
  run->footer(KindsFooter());

  CLI::App* nightly = app.add_subcommand(
      "nightly",
      "Run a suite as tonight's run: append its summary to a history and compare it, trial by "
      "trial, with the last night of the same suite and config (exit 3 on a significant drop)");
  gd::harness::NightlyOptions nightly_options;
  std::string nightly_suite;
  std::vector<std::string> nightly_overrides;
  nightly->add_option("SUITE", nightly_suite, "Suite file")->required()->check(CLI::ExistingFile);
  nightly->add_option("OVERRIDES", nightly_overrides, "key.path=value, as for run");
  nightly->add_option("--history", nightly_options.history, "The history (SQLite; made if absent)")
      ->required();
  nightly->add_option("--alpha", nightly_options.alpha, "Significance level of the paired test");
  add_run_options(nightly);

  CLI::App* submit = app.add_subcommand(
      "submit",
      "Run a suite on a Slurm cluster: a job array, one resumable shard per task, and a merge "
      "job after it (OUT/merged)");
  std::string submit_suite, submit_out;
  std::vector<std::string> submit_overrides;
  bool submit_slurm = false, submit_dry_run = false;
  gd::harness::SlurmOptions slurm;
  submit->add_option("SUITE", submit_suite, "Suite file")->required()->check(CLI::ExistingFile);
  submit->add_option("OVERRIDES", submit_overrides, "key.path=value, as for run");
  submit->add_option("--out", submit_out, "Output folder: OUT/shard_I, OUT/merged, OUT/slurm")
      ->required()
      ->check(non_empty);
  submit->add_flag("--slurm", submit_slurm, "Submit to Slurm (the scheduler supported)")
      ->required();
  submit->add_option("--shards", slurm.shards, "Array tasks, one shard each")
      ->check(CLI::PositiveNumber);
  submit->add_option("--partition", slurm.partition, "Slurm partition (default: the cluster's)");
  submit->add_option("--time", slurm.time, "Slurm time limit per task, e.g. 02:00:00");
  submit->add_option("--cpus-per-task", slurm.cpus_per_task, "CPUs per task, its --threads")
      ->check(CLI::PositiveNumber);
  submit->add_flag("--dry-run", submit_dry_run, "Print the scripts and commands; submit nothing");

  CLI::App* dashboard =
      app.add_subcommand("dashboard",
                         "Write a static page over a nightly history: trends, the latest table, "
                         "its regressions with their trials' renders");
  std::string dashboard_db, dashboard_out;
  gd::results::DashboardOptions dashboard_options;
  dashboard->add_option("DB", dashboard_db, "The history (gdbench nightly --history)")
      ->required()
      ->check(CLI::ExistingFile);
  dashboard->add_option("--out", dashboard_out, "The folder for index.html")->required();
  dashboard->add_option("--alpha", dashboard_options.alpha,
                        "Significance level of the paired test");
  dashboard->add_option("--camera", dashboard_options.camera,
                        "The render linked for a regressed trial");

  CLI::App* eval = app.add_subcommand("eval",
                                      "Evaluate stored grasps: a dataset's own grasps "
                                      "(dexgraspnet), or a method's predictions (taskgrasp)");
  std::string benchmark = "dexgraspnet", root, hand, protocol = "dexgraspnet", split;
  int grasps_per_object = 0;
  std::string predictions;
  eval->add_option("--benchmark", benchmark,
                   "dexgraspnet (a tree's own grasps), dexgraspbench (DexGraspBench grasp files), "
                   "taskgrasp (a method's predictions)")
      ->check(CLI::IsMember({"dexgraspnet", "dexgraspbench", "taskgrasp"}));
  eval->add_option(
          "--root", root,
          "The benchmark's folder (DexGraspNet: with meshdata/ and dataset/; DexGraspBench: the "
          "folder with graspdata/, objects by obj_path beside or above it; TaskGrasp: the "
          "release's taskgrasp/ folder)")
      ->required()
      ->check(non_empty);
  eval->add_option(
      "--hand", hand,
      "dexgraspnet: a built-in hand (allegro, shadow, robotiq-2f85) or a URDF/MJCF file");
  eval->add_option("--predictions", predictions, "taskgrasp: the method's predictions, JSON Lines");
  eval->add_option("--protocol", protocol, "Success protocol preset (dexgraspnet, dexgraspbench)");
  eval->add_option("--split", split,
                   "dexgraspnet: a label for tables (default: the root's folder name); taskgrasp: "
                   "MODE/FOLD, e.g. t/0");
  eval->add_option("--grasps-per-object", grasps_per_object,
                   "Evaluate an evenly spaced subset of each object's grasps");
  std::string asset_root;
  eval->add_option("--asset-root", asset_root,
                   "Resolve the hand MJCF's mesh files here instead of its meshdir");
  eval->add_option("OVERRIDES", overrides, "key.path=value overrides, as for run");
  add_run_options(eval);

  CLI::App* report = app.add_subcommand("report", "Print a run's tables");
  std::string report_dir, format = "md";
  std::vector<std::string> group_by;
  report->add_option("DIR", report_dir, "A run folder")->required()->check(CLI::ExistingDirectory);
  report->add_option("--format", format, "md, tex, csv or json (a --layout: md or tex)")
      ->check(CLI::IsMember({"md", "tex", "csv", "json"}));
  std::string layout;
  bool layout_n = false, layout_ci = false;
  report
      ->add_option("--layout", layout,
                   "A paper table (docs/reports.md): taskgrasp (Table I), dex (Table II, by the "
                   "suite's categories), ablation (variants), generators (demonstration "
                   "sources), manipulation (Table IV: stage counts per task)")
      ->check(CLI::IsMember({"taskgrasp", "dex", "ablation", "generators", "manipulation"}));
  report->add_flag("--n", layout_n, "With --layout: each cell's trial count");
  bool report_outcomes = false;
  report->add_flag("--outcomes", report_outcomes,
                   "Also print where each row's trials ended: held, or the phase a failed grasp "
                   "failed in (start, approach, closing, squeeze, lift, the pull's axis, ...)");
  std::vector<std::string> layout_figures;
  report->add_option("--figure", layout_figures,
                     "With --layout ablation or generators: also draw the grouped-bar figure "
                     "(.svg or .png; repeatable)");
  report->add_flag("--ci", layout_ci,
                   "With --layout: Success and Intent with their 95 % intervals");
  report->add_option("--group-by", group_by,
                     "Row keys (default: benchmark split hand method variant demos)");
  report
      ->add_option("--columns", columns,
                   "md/tex column groups: split (benchmark/split), or hand (the paper's Tables I "
                   "and II)")
      ->check(CLI::IsMember({"split", "hand"}));

  CLI::App* export_plans = app.add_subcommand(
      "export-plans",
      "Write a run's executed grasps as imported-grasp JSONL (docs/imported.md), for another "
      "suite's `imported` method");
  std::string export_dir, export_out, export_method, export_variant;
  export_plans->add_option("DIR", export_dir, "A run folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  export_plans->add_option("--out", export_out, "The JSONL file to write")->required();
  export_plans->add_option("--method", export_method, "Only this method's trials");
  export_plans->add_option("--variant", export_variant, "Only this variant's trials");

  CLI::App* export_rollouts = app.add_subcommand(
      "export",
      "Write a task's successful rollouts as a robomimic-style HDF5 dataset for policy learning "
      "(docs/manipulation.md)");
  std::string export_suite;
  std::vector<std::string> export_overrides;
  gd::harness::PolicyExportOptions export_options;
  std::string export_file;
  export_rollouts
      ->add_option("SUITE", export_suite, "Suite file, e.g. benchmarks/manipulation.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  export_rollouts->add_option("OVERRIDES", export_overrides, "key.path=value, as for `run`");
  export_rollouts->add_option("--task", export_options.task, "The task, e.g. pull_tissue")
      ->required();
  export_rollouts->add_option("--hand", export_options.hand, "The suite's hand, e.g. shadow")
      ->required();
  export_rollouts
      ->add_option("--method", export_options.method_index,
                   "Which of the suite's methods plans (0-based)")
      ->capture_default_str();
  export_rollouts->add_option("--rollouts", export_options.rollouts, "Successful rollouts to write")
      ->capture_default_str();
  export_rollouts
      ->add_option("--max-trials", export_options.max_trials,
                   "Trials to try at most (0: 4 x rollouts)")
      ->capture_default_str();
  export_rollouts->add_option("--image-size", export_options.image_size, "Camera image side, px")
      ->capture_default_str();
  export_rollouts
      ->add_option("--control-hz", export_options.control_hz, "Samples per simulated second")
      ->capture_default_str();
  export_rollouts->add_flag("--depth", export_options.depth, "Also a depth image per sample");
  export_rollouts->add_option("--out", export_file, "The .hdf5 file to write")->required();

  CLI::App* import_grasps = app.add_subcommand(
      "import-grasps",
      "Convert another method's published grasp output into imported-grasp JSONL "
      "(docs/imported.md), for a suite's `imported` method");
  std::string import_format, import_file, grasps_out;
  gd::assets::GraspFormatOptions import_options;
  {
    std::vector<std::string> format_help;
    for (const gd::assets::GraspFormat& format : gd::assets::GraspFormats())
      format_help.push_back(format.name + ": " + format.description);
    import_grasps
        ->add_option("FORMAT", import_format,
                     "One of:\n  " + fmt::format("{}", fmt::join(format_help, "\n  ")))
        ->required();
  }
  import_grasps->add_option("FILE", import_file, "The method's output file (or folder)")
      ->required()
      ->check(CLI::ExistingPath);
  import_grasps->add_option("--out", grasps_out, "The JSONL file to write")->required();
  import_grasps->add_option("--hand", import_options.hand,
                            "The hand every line is for (default: the format's own; none "
                            "for TaskGrasp candidates and DexGraspNet records)");
  import_grasps
      ->add_option("--objects", import_options.objects,
                   "dexgys: the object set holding each obj_id's mesh (for its bounding box)")
      ->check(CLI::ExistingDirectory);
  import_grasps
      ->add_option("--split", import_options.split,
                   "gcngrasp: the TaskGrasp split file the predictions were made on")
      ->check(CLI::ExistingFile);
  import_grasps->add_option("--object", import_options.object,
                            "dexgraspnet / one unidexgrasp file: the object code (default: "
                            "the file's stem / folder)");
  import_grasps->add_option("--fold", import_options.fold,
                            "graspmolmo: the fold to import (default: the only one)");

  CLI::App* sheet = app.add_subcommand(
      "sheet",
      "Real-robot and manipulation sheets: a CSV template out, filled sheets in as "
      "the paper's Tables III and IV (docs/sheets.md)");
  sheet->require_subcommand(1);
  CLI::App* sheet_make =
      sheet->add_subcommand("make", "Write a CSV template to fill in at the robot");
  std::string sheet_kind = "grasp", sheet_out;
  gd::results::SheetRequest sheet_request;
  sheet_make
      ->add_option("--kind", sheet_kind, "grasp (object x trial) or manipulation (task x stage)")
      ->check(CLI::IsMember({"grasp", "manipulation"}))
      ->capture_default_str();
  sheet_make->add_option("--methods", sheet_request.methods, "Method names")
      ->required()
      ->delimiter(',');
  sheet_make
      ->add_option("--items", sheet_request.items,
                   "grasp: object names; manipulation: task:object pairs (comma-separated)")
      ->required()
      ->delimiter(',');
  sheet_make->add_option("--trials", sheet_request.trials, "Trials per item and method")
      ->capture_default_str();
  sheet_make->add_option("--out", sheet_out, "The CSV file to write")->required();
  CLI::App* sheet_ingest =
      sheet->add_subcommand("ingest", "Check a filled sheet and print its table");
  std::string sheet_file, sheet_format = "md";
  sheet_ingest->add_option("FILE", sheet_file, "A filled sheet")
      ->required()
      ->check(CLI::ExistingFile);
  sheet_ingest->add_option("--format", sheet_format, "md or tex")
      ->check(CLI::IsMember({"md", "tex"}))
      ->capture_default_str();

  CLI::App* merge = app.add_subcommand("merge", "Merge shard outputs into one run");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  merge->add_option("DIR", merge_dirs, "Shard folders")->required()->expected(1, -1);
  merge->add_option("--out", merge_out, "Merged run folder (must not hold a run yet)")
      ->required()
      ->check(non_empty);

  CLI::App* assets =
      app.add_subcommand("assets", "Read and check benchmark assets and hand models");
  assets->require_subcommand(1);
  CLI::App* inspect = assets->add_subcommand(
      "inspect",
      "Print what the readers make of a DexGraspNet tree, a folder of objects, a mesh, a grasp "
      "file, or a hand");
  std::string inspect_path, inspect_hand, inspect_annotations;
  std::vector<std::string> search_paths;
  inspect->add_option("PATH", inspect_path,
                      "DexGraspNet-layout folder, folder of objects (docs/objects.md), mesh file "
                      "(.obj/.stl/.ply) or .npy file");
  inspect->add_option("--annotations", inspect_annotations,
                      "Folder of <object>/parts.json, tasks.json, ... read first (as a suite's "
                      "`annotations`)");
  inspect->add_option("--hand", inspect_hand,
                      "A built-in hand (allegro, shadow, robotiq-2f85) or a URDF/MJCF file");
  inspect->add_option("--search-path", search_paths,
                      "Folder to resolve package:// and relative mesh paths in (repeatable)");
  inspect->add_option("--asset-root", asset_root,
                      "Resolve an MJCF's mesh/texture files here instead of its meshdir");
  inspect->callback([&] {
    if (inspect_path.empty() && inspect_hand.empty())
      throw CLI::ValidationError("give PATH, --hand, or both");
  });
  CLI::App* make_mini = assets->add_subcommand(
      "make-mini",
      "Write the embedded mini suite's objects (DexGraspNet layout, with part labels)");
  std::string mini_dir;
  make_mini->add_option("DIR", mini_dir, "Output folder")->required()->check(non_empty);
  CLI::App* label_parts = assets->add_subcommand(
      "label-parts",
      "Label an object's pieces, faces or points by geometric regions (YAML, object frame, "
      "metres; see docs/part-labels.md) and write parts.json");
  std::string regions_file, label_object, label_per, label_out;
  label_parts->add_option("REGIONS", regions_file, "Regions file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  label_parts
      ->add_option("OBJECT", label_object,
                   "A mesh file (each OBJ group a piece, e.g. DexGraspNet's "
                   "coacd/decomposed.obj), or a TaskGrasp scan: fused_pc_clean.npy or its "
                   "folder (points centred as the TaskGrasp reader does)")
      ->required()
      ->check(CLI::ExistingPath);
  label_parts
      ->add_option("--per", label_per,
                   "piece: each mesh piece takes the label covering most of its area; face: each "
                   "triangle by its centroid; point: each cloud point")
      ->required()
      ->check(CLI::IsMember({"piece", "face", "point"}));
  label_parts->add_option("--out", label_out,
                          "Output file (default: parts.json beside the object, where the "
                          "readers look for it)");

  CLI::App* render_parts = assets->add_subcommand(
      "render-parts",
      "Draw each object of a DexGraspNet-layout tree or a folder of objects from three sides, its "
      "parts coloured, with its tasks listed: to review part and task annotations");
  std::string parts_root, parts_annotations, parts_object, parts_out;
  render_parts->add_option("ROOT", parts_root, "DexGraspNet-layout folder or folder of objects")
      ->required()
      ->check(CLI::ExistingDirectory);
  render_parts
      ->add_option("--annotations", parts_annotations,
                   "Folder of <code>/parts.json and tasks.json read instead of the "
                   "ones beside the meshes")
      ->check(CLI::ExistingDirectory);
  render_parts->add_option("--object", parts_object, "One object code (default: every object)");
  render_parts->add_option("--out", parts_out, "Output folder for <code>.png")
      ->required()
      ->check(non_empty);

  CLI::App* compare = app.add_subcommand(
      "compare",
      "Compare two runs of a suite trial by trial; exit 3 when B's success is significantly lower");
  std::string compare_a, compare_b;
  double compare_alpha = 0.05;
  compare->add_option("DIR_A", compare_a, "The baseline run")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare->add_option("DIR_B", compare_b, "The run to judge")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare->add_option("--alpha", compare_alpha, "Significance level of the exact McNemar test")
      ->check(CLI::Range(0.0, 1.0));

  CLI::App* figures = app.add_subcommand(
      "figures",
      "Compose figures from a run's renders: each task's views across hands, side by side");
  std::string figures_dir, figures_camera = "front";
  figures->add_option("DIR", figures_dir, "A run folder rendered with render.enabled")
      ->required()
      ->check(CLI::ExistingDirectory);
  figures->add_option("--camera", figures_camera, "Which view (a name of render.cameras)");

  CLI::App* demo = app.add_subcommand(
      "demo",
      "Demonstration bundles: demo.json, frames.npz and images (format in docs/demonstrations.md)");
  demo->require_subcommand(1);
  CLI::App* demo_check = demo->add_subcommand(
      "check", "Check a bundle: print 'DIR: ok (...)', or every problem on its own line (exit 1)");
  demo_check->footer(
      "Checks the schema, array shapes and dtypes, rigid poses and rotations (1e-6), the wrist "
      "keypoint at X_CW's origin (1 mm), grasp_frame, and every flagged image's PNG type and "
      "size. Each problem names the file, the field and the frame. Exit 0 sound, 1 problems, 2 "
      "bad usage.");
  std::string demo_dir;
  demo_check->add_option("DIR", demo_dir, "The bundle's folder (the one holding demo.json)")
      ->required()
      ->check(CLI::ExistingDirectory);

  CLI::App* demo_synth = demo->add_subcommand(
      "synth",
      "Synthetic demonstrations (no neural model) of the mini suite's tasks: the synthetic "
      "hand's functional grasp, rendered RGB-D, optionally corrupted");
  std::string synth_object, synth_task, synth_out;
  gd::benchmarks::synthetic::SyntheticDemoOptions synth;
  bool synth_no_render = false;
  demo_synth->add_option("--object", synth_object, "A mini object code (default: all)");
  demo_synth->add_option("--task", synth_task, "One of its tasks (default: all)");
  demo_synth
      ->add_option("--profile", synth.corruption.name,
                   "Corruption: clean, scale-drift, noisy, depth-affine, single-frame, "
                   "hallucinating (docs/demonstrations.md)")
      ->check(CLI::IsMember(gd::benchmarks::synthetic::CorruptionProfileNames()))
      ->capture_default_str();
  demo_synth->add_option("--strength", synth.corruption.strength, "The profile's strength")
      ->capture_default_str();
  demo_synth->add_option("--seed", synth.seed, "Seed of the grasp and the corruption")
      ->capture_default_str();
  demo_synth->add_option("--frames", synth.num_frames, "Frames")->capture_default_str();
  demo_synth->add_option("--grasp-frame", synth.grasp_frame, "The grasp's frame")
      ->capture_default_str();
  demo_synth->add_flag("--no-render", synth_no_render, "Poses and keypoints only, no images");
  demo_synth
      ->add_option("--out", synth_out,
                   "The bundle's folder with --object and --task, else a folder of "
                   "<object>-<task>/ bundles")
      ->required();

  CLI::App* demo_import = demo->add_subcommand(
      "import", "A bundle from HaMeR per-frame outputs, Video-Depth-Anything depth and frames");
  gd::assets::DemoImportRequest import;
  std::string import_out, import_depth, import_frames;
  demo_import
      ->add_option(
          "--hamer", import.hamer_dir,
          "Folder of per-frame HaMeR outputs 00000.npz, ... (keys in docs/demonstrations.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  demo_import->add_option("--depth", import_depth,
                          "Video-Depth-Anything *_depths.npz, or a folder of frame_%05d.exr");
  demo_import
      ->add_option("--depth-units", import.depth_units,
                   "relative-disparity (VDA's relative models) or metres (its metric models)")
      ->capture_default_str();
  demo_import->add_option("--frames", import_frames, "Folder of the video's frames (PNG/JPEG)");
  demo_import->add_option("--instruction", import.instruction, "What the demonstration does");
  demo_import->add_option("--task", import.task, "The task label")->required();
  demo_import->add_option("--object", import.object, "The benchmark's object code")->required();
  demo_import->add_option("--part", import.part, "The task part")->required();
  demo_import->add_option("--generator", import.generator, "The video generator's name")
      ->required();
  demo_import->add_option("--prompt", import.prompt, "The generator's prompt, verbatim");
  demo_import->add_option("--grasp-frame", import.grasp_frame, "The frame where the hand holds")
      ->required();
  demo_import->add_option("--out", import_out, "The bundle's folder")->required()->check(non_empty);

  CLI::App* demo_dexmv = demo->add_subcommand(
      "import-dexmv",
      "A bundle from a DexMV recording: hand keypoints and MANO joint poses in its hand camera, "
      "object pose estimates in its object camera (docs/demonstrations.md)");
  gd::assets::DexmvImportRequest dexmv;
  std::string dexmv_out;
  demo_dexmv->add_option("SEQUENCE", dexmv.sequence, "Folder with hand_pose/ and object_pose/")
      ->required()
      ->check(CLI::ExistingDirectory);
  demo_dexmv->add_option("--object", dexmv.object, "The benchmark's object code")->required();
  demo_dexmv->add_option("--task", dexmv.task, "The task label")->required();
  demo_dexmv->add_option("--part", dexmv.part, "The task part")->required();
  demo_dexmv->add_option("--instruction", dexmv.instruction, "What the demonstration does");
  demo_dexmv->add_option(
      "--object-key", dexmv.object_key,
      "The object_pose dicts' key (DexMV's YCB-Video id; default: the only key)");
  demo_dexmv
      ->add_option("--pose-tool", dexmv.pose_tool,
                   "Who estimated the object poses (object_poses: estimate:<tool>)")
      ->capture_default_str();
  demo_dexmv->add_option("--grasp-frame", dexmv.grasp_frame,
                         "The frame where the hand holds, from 0 (default: the nearest "
                         "fingertips before the object moves)");
  demo_dexmv->add_option("--out", dexmv_out, "The bundle's folder")->required()->check(non_empty);

  CLI::App* demo_generate = demo->add_subcommand(
      "generate",
      "Fresh demonstrations through configured providers: generate, verify, regenerate until "
      "accepted (at most max_tries), cached by request");
  std::string generate_spec, generate_cache = "out/provider-cache", generate_out;
  gd::harness::DemoGenerationRequest generate_request;
  demo_generate
      ->add_option(
          "PROVIDERS", generate_spec,
          "YAML: generator, verifier (optional), max_tries, key_frames (docs/providers.md)")
      ->required()
      ->check(CLI::ExistingFile);
  demo_generate->add_option("--object", generate_request.object, "The object code")->required();
  demo_generate->add_option("--task", generate_request.task, "The task")->required();
  demo_generate->add_option("--part", generate_request.part,
                            "The task part (default: the mini suite's)");
  demo_generate->add_option("--instruction", generate_request.instruction,
                            "The instruction (default: the mini suite's)");
  demo_generate->add_option("--cache", generate_cache, "The providers' cache folder")
      ->capture_default_str();
  demo_generate->add_option("--out", generate_out, "Where the accepted bundle goes")
      ->required()
      ->check(non_empty);

  const gd::cli::SurveyCommands survey(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    ParseShard(shard, run_options);
    if (run->parsed() || nightly->parsed() || eval->parsed() || demo_generate->parsed())
      InstallStopHandlers();
    if (run->parsed()) {
      return Run(gd::harness::LoadSuite(suite_path, overrides), run_options, columns);
    }
    if (nightly->parsed()) {
      nightly_options.run = run_options;
      return Nightly(gd::harness::LoadSuite(nightly_suite, nightly_overrides), nightly_options,
                     columns);
    }
    if (submit->parsed()) {
      // Bad input stops here, not on the cluster.
      gd::harness::LoadSuite(submit_suite, submit_overrides);
      const gd::harness::SlurmScripts scripts = gd::harness::MakeSlurmScripts(
          fs::read_symlink("/proc/self/exe"), submit_suite, submit_overrides, submit_out, slurm);
      if (submit_dry_run) {
        std::cout << "# " << (scripts.dir / "array.sbatch").string() << "\n"
                  << scripts.array << "\n# " << (scripts.dir / "merge.sbatch").string() << "\n"
                  << scripts.merge << "\n# submitted as:\n"
                  << "sbatch --parsable " << (scripts.dir / "array.sbatch").string() << "\n"
                  << "sbatch --parsable --dependency=afterok:<array job> "
                  << (scripts.dir / "merge.sbatch").string() << "\n";
        return 0;
      }
      const gd::harness::SlurmSubmission jobs = gd::harness::SubmitToSlurm(scripts);
      std::cout << fmt::format(
          "submitted job array {} ({} shards) and merge job {} after it; results in {}\n",
          jobs.array_job, slurm.shards, jobs.merge_job,
          (fs::absolute(submit_out) / "merged").string());
      return 0;
    }
    if (dashboard->parsed()) {
      const gd::results::DashboardResult page = gd::results::WriteDashboard(
          gd::results::RunHistory::Open(dashboard_db), dashboard_out, dashboard_options);
      std::cout << page.files.front().string() << "\n";
      std::cerr << fmt::format("gdbench: {} groups, {} regression(s) in the latest night\n",
                               page.groups, page.latest_regressions);
      return 0;
    }
    if (eval->parsed() && benchmark == "taskgrasp") {
      if (predictions.empty() || split.size() != 3 || split[1] != '/' ||
          std::string("toi").find(split[0]) == std::string::npos ||
          !std::isdigit(static_cast<unsigned char>(split[2]))) {
        throw gd::InputError(
            "eval --benchmark taskgrasp: needs --predictions FILE and --split MODE/FOLD (t/0, o/0, "
            "i/0)");
      }
      gd::harness::TaskGraspEvalRequest request{root,        split[0], split[2] - '0',
                                                predictions, "",       run_options.out};
      std::cout << gd::results::FormatTable(gd::harness::RunTaskGraspEval(request),
                                            gd::results::TableFormat::kMarkdown);
      return 0;
    }
    if (eval->parsed()) {
      if (hand.empty())
        throw gd::InputError(fmt::format("eval --benchmark {}: needs --hand", benchmark));
      // The same machinery as `run`, on a suite made from the flags; built
      // as a YAML tree so that any character in a path survives.
      const fs::path root_path = fs::absolute(root);
      YAML::Node doc;
      doc["suite"] = "eval-" + benchmark;
      YAML::Node entry;
      entry["name"] = benchmark;
      entry["root"] = root_path.string();
      entry["split"] = split.empty() ? root_path.filename().string() : split;
      entry["grasps_per_object"] = grasps_per_object;
      doc["benchmarks"].push_back(entry);
      YAML::Node hand_entry;
      hand_entry["source"] = fs::path(hand).has_parent_path() ? fs::absolute(hand).string() : hand;
      if (!asset_root.empty()) hand_entry["asset_root"] = fs::absolute(asset_root).string();
      doc["hands"].push_back(hand_entry);
      doc["methods"].push_back("dataset");
      doc["protocol"] = protocol;
      const std::string yaml = YAML::Dump(doc);
      return Run(gd::harness::ParseSuite(yaml, "gdbench eval", fs::current_path(), overrides),
                 run_options, columns);
    }
    if (survey.parsed()) return survey.Run();
    if (report->parsed() && !layout.empty()) {
      std::cout << PaperTable(report_dir, layout, format, layout_n, layout_ci, layout_figures);
      return 0;
    }
    if (report->parsed()) {
      const auto summary = group_by.empty() ? gd::results::SummarizeRun(report_dir)
                                            : gd::results::SummarizeRun(report_dir, group_by);
      std::cout << gd::results::FormatTable(summary, gd::results::ParseTableFormat(format),
                                            ColumnsOf(columns));
      if (report_outcomes) {
        const std::vector<std::string>& keys =
            group_by.empty() ? gd::results::DefaultGroupBy() : group_by;
        std::cout << "\nWhere the trials ended:\n\n"
                  << gd::results::FormatFailedPhases(
                         gd::results::FailedPhases(gd::results::OpenRun(report_dir).LoadAll(),
                                                   keys),
                         keys);
      }
      if (format == "md") {
        const std::string ablation = gd::results::FormatPairedTable(
            gd::results::ComparePairedVariants(gd::results::OpenRun(report_dir).LoadAll()));
        if (!ablation.empty())
          std::cout << "\nAblations, paired against the full pipeline:\n\n" << ablation;
      }
      return 0;
    }
    if (sheet_make->parsed()) {
      sheet_request.kind = sheet_kind == "grasp" ? gd::results::SheetKind::kGrasp
                                                 : gd::results::SheetKind::kManipulation;
      const std::string text = gd::results::MakeSheet(sheet_request);
      std::ofstream file(sheet_out);
      if (!(file << text) || !file.flush())
        throw std::runtime_error(fmt::format("{}: cannot be written", sheet_out));
      std::cerr << fmt::format("wrote {}\n", sheet_out);
      return 0;
    }
    if (sheet_ingest->parsed()) {
      std::cout << gd::results::FormatSheetTable(gd::results::ReadSheet(sheet_file),
                                                 gd::results::ParseTableFormat(sheet_format));
      return 0;
    }
    if (import_grasps->parsed()) {
      return ImportGrasps(import_format, import_file, grasps_out, import_options);
    }
    if (export_rollouts->parsed()) {
      export_options.out = export_file;
      export_options.on_trial = [&export_options](int written, int tried,
                                                  const std::string& outcome) {
        std::cerr << fmt::format("export: trial {}: {}; {}/{} rollouts written\n", tried, outcome,
                                 written, export_options.rollouts);
      };
      const gd::harness::PolicyExportReport done = gd::harness::ExportRollouts(
          gd::harness::LoadSuite(export_suite, export_overrides), export_options);
      std::cout << fmt::format("{}: {} rollouts ({} samples) of {} trials, {:.1f} MB, {:.1f} s\n",
                               export_file, done.written, done.samples, done.tried,
                               done.bytes / 1e6, done.seconds);
      if (done.written < export_options.rollouts) {
        std::cerr << fmt::format(
            "export: only {} of {} rollouts succeeded in {} trials (raise --max-trials)\n",
            done.written, export_options.rollouts, done.tried);
        return 1;
      }
      return 0;
    }
    if (export_plans->parsed()) {
      return ExportPlans(export_dir, export_out, export_method, export_variant);
    }
    if (merge->parsed()) {
      std::vector<fs::path> dirs(merge_dirs.begin(), merge_dirs.end());
      gd::results::MergeRuns(dirs, merge_out);
      std::cout << gd::results::FormatTable(gd::results::SummarizeRun(merge_out),
                                            gd::results::TableFormat::kMarkdown);
      return 0;
    }
    if (compare->parsed()) {
      const auto comparisons = gd::results::ComparePairedRuns(
          gd::results::OpenRun(compare_a).LoadAll(), gd::results::OpenRun(compare_b).LoadAll());
      if (comparisons.empty()) {
        throw gd::InputError(
            fmt::format("{} and {}: no trial of one is in the other (the same "
                        "suite gives the same trial ids)",
                        compare_a, compare_b));
      }
      std::cout << gd::results::FormatRunComparison(comparisons, compare_alpha);
      const auto regressions =
          std::count_if(comparisons.begin(), comparisons.end(),
                        [&](const auto& c) { return gd::results::IsRegression(c, compare_alpha); });
      std::cerr << fmt::format(
          "gdbench: {} group(s) compared, {} significant regression(s) at p < {}\n",
          comparisons.size(), regressions, compare_alpha);
      return regressions > 0 ? 3 : 0;
    }
    if (figures->parsed()) {
      for (const fs::path& file : gd::harness::WriteAcrossHandsFigures(figures_dir, figures_camera))
        std::cout << file.string() << "\n";
      return 0;
    }
    if (demo_check->parsed()) return CheckDemo(demo_dir);
    if (demo_synth->parsed()) {
      synth.render = !synth_no_render;
      return SynthesizeDemos(synth_object, synth_task, synth, synth_out);
    }
    if (demo_generate->parsed())
      return GenerateDemoBundle(generate_spec, generate_request, generate_cache, generate_out);
    if (demo_dexmv->parsed()) {
      const gd::assets::DemoBundle bundle = gd::assets::ImportDexmvSequence(dexmv);
      gd::assets::WriteDemoBundle(dexmv_out, bundle);
      std::cerr << "gdbench: note: " << bundle.notes << "\n";
      return CheckDemo(dexmv_out);
    }
    if (demo_import->parsed()) {
      if (!import_depth.empty()) import.depth = import_depth;
      if (!import_frames.empty()) import.frames_dir = import_frames;
      return ImportDemoBundle(import, import_out);
    }
    if (inspect->parsed()) {
      gd::assets::HandLoadOptions hand_options;
      hand_options.search_paths.assign(search_paths.begin(), search_paths.end());
      hand_options.asset_root = asset_root;
      if (!inspect_path.empty())
        std::cout << gd::harness::InspectAssets(inspect_path, inspect_annotations);
      if (!inspect_hand.empty()) std::cout << gd::harness::InspectHand(inspect_hand, hand_options);
    } else if (make_mini->parsed()) {
      gd::benchmarks::WriteMiniSuite(mini_dir);
      std::cerr << fmt::format("wrote the mini suite to {}\n", mini_dir);
    } else if (label_parts->parsed()) {
      LabelParts(regions_file, label_object, label_per, label_out);
    } else if (render_parts->parsed()) {
      RenderParts(parts_root, parts_annotations, parts_object, parts_out);
    }
  } catch (const gd::InputError& e) {
    std::cerr << "gdbench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const gd::harness::RunInterrupted& e) {
    std::cerr << "gdbench: " << e.what() << "\n";
    return e.signal() > 0 ? 128 + e.signal() : kExitFailedRun;
  } catch (const gd::results::ResultsError& e) {
    std::cerr << "gdbench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "gdbench: failed: " << e.what() << "\n";
    return kExitFailedRun;
  }
  return 0;
}
