#include "harness/cli/survey_command.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "results/survey.h"
#include "results/tables.h"

namespace gd::cli {
namespace {

std::string AlphaText(const results::AlphaResult& a) {
  if (std::isnan(a.alpha)) {
    return fmt::format("undefined ({} items with two or more answers, {} answers)",
                       a.pairable_units, a.pairable_values);
  }
  return fmt::format("{:.3f} over {} items, {} answers", a.alpha, a.pairable_units,
                     a.pairable_values);
}

}  // namespace

struct SurveyCommands::State {
  CLI::App* make = nullptr;
  CLI::App* ingest = nullptr;
  std::string dir;
  results::SurveyOptions options;
  bool force = false;
  std::vector<std::string> files;
};

SurveyCommands::SurveyCommands(CLI::App& app) : state_(std::make_shared<State>()) {
  State& s = *state_;
  CLI::App* survey = app.add_subcommand(
      "survey", "Blinded human survey of a run's grasps: Intent (1-5) and right part (yes/no)");
  survey->require_subcommand(1);

  s.make = survey->add_subcommand(
      "make",
      "Write DIR/survey/: index.html (self-contained, opens from file://), images/, "
      "template.csv, and key.json (item -> trial; keep it from the raters)");
  s.make->add_option("DIR", s.dir, "A run folder")->required()->check(CLI::ExistingDirectory);
  s.make->add_option("--raters", s.options.raters, "Raters (ids r1, r2, ...)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  s.make
      ->add_option("--per-rater", s.options.per_rater,
                   "Items per rater, dealt out balanced (default 0: every item)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  s.make->add_option("--seed", s.options.seed, "Seed of the item ids, the sample and the orders")
      ->capture_default_str();
  s.make->add_flag("--force", s.force, "Replace an existing survey (and its key)");

  s.ingest = survey->add_subcommand(
      "ingest",
      "Check raters' CSVs against key.json, store them (results.sqlite, table ratings), and "
      "rewrite summary.json and tables/ with intent, pia_human and Krippendorff's alpha");
  s.ingest->add_option("DIR", s.dir, "A run folder with survey/key.json")
      ->required()
      ->check(CLI::ExistingDirectory);
  s.ingest->add_option("FILE", s.files, "Rating CSVs (rater,item,intent,part_correct)")
      ->required()
      ->expected(1, -1)
      ->check(CLI::ExistingFile);
}

bool SurveyCommands::parsed() const { return state_->make->parsed() || state_->ingest->parsed(); }

int SurveyCommands::Run() const {
  const State& s = *state_;
  if (s.make->parsed()) {
    const results::SurveyPlan plan = results::MakeSurvey(s.dir, s.options, s.force);
    int unrendered = 0;
    for (const results::SurveyItem& item : plan.items) unrendered += item.images.empty();
    const std::filesystem::path out = std::filesystem::path(s.dir) / results::kSurveyFolder;
    std::cout << fmt::format(
        "{}: {} items, {} rater{} × {} items; give raters index.html and "
        "images/, keep key.json\n",
        out.string(), plan.items.size(), plan.raters.size(), plan.raters.size() == 1 ? "" : "s",
        plan.assignments.at(plan.raters[0]).size());
    if (unrendered > 0) {
      std::cerr << fmt::format(
          "gdbench: note: {} item{} without views (no DIR/renders/<trial_id>/*.png): shown as "
          "\"no render\"\n",
          unrendered, unrendered == 1 ? "" : "s");
    }
    return 0;
  }
  std::vector<std::filesystem::path> files(s.files.begin(), s.files.end());
  const results::IngestReport report = results::IngestSurvey(s.dir, files);
  std::cerr << fmt::format("gdbench: stored {} ratings from {} file{} in {}\n", report.ratings,
                           report.files, report.files == 1 ? "" : "s",
                           (std::filesystem::path(s.dir) / "results.sqlite").string());
  std::cout << results::FormatTable(report.summary, results::TableFormat::kMarkdown);
  std::cout << "intent: Krippendorff's alpha (ordinal) " << AlphaText(report.intent_alpha) << "\n";
  std::cout << "part_correct: Krippendorff's alpha (nominal) " << AlphaText(report.part_alpha)
            << "\n";
  return 0;
}

}  // namespace gd::cli
