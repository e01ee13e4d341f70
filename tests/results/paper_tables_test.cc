#include "results/paper_tables.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "results/error.h"
#include "tests/support/test_support.h"

namespace {

using gd::results::FormatPaperTable;
using gd::results::PaperLayout;
using gd::results::PaperTableOptions;
using gd::results::TableFormat;
using gd::results::TrialRecord;
using ::testing::HasSubstr;
using ::testing::Not;

TrialRecord Trial(const std::string& hand, const std::string& method, const std::string& object,
                  const std::string& task, bool success, double pia,
                  const std::string& benchmark = "objects", const std::string& split = "real",
                  const std::string& variant = "full", const std::string& demos = "") {
  TrialRecord r;
  r.trial_id =
      fmt::format("{}|{}|{}|{}|{}|{}|{}", hand, method, variant, demos, object, task, split);
  r.benchmark = benchmark;
  r.split = split;
  r.hand = hand;
  r.method = method;
  r.variant = variant;
  r.demos = demos;
  r.object = object;
  r.task = task;
  r.status = success ? gd::results::TrialStatus::kSuccess : gd::results::TrialStatus::kFailed;
  r.metrics["success"] = success;
  r.metrics["pia"] = pia;
  return r;
}

PaperTableOptions Dex(TableFormat format = TableFormat::kMarkdown) {
  PaperTableOptions options;
  options.layout = PaperLayout::kDex;
  options.format = format;
  options.categories = {{"Kitchenware", {"ycb/025_mug/*", "mujoco_mug"}},
                        {"Mechanic tool", {"workshop_tools/*"}}};
  return options;
}

std::vector<TrialRecord> DexTrials() {
  return {Trial("allegro", "graspdreamer", "ycb/025_mug/v0", "drink", true, 1),
          Trial("allegro", "graspdreamer", "mujoco_mug", "pour", false, 0),
          Trial("allegro", "graspdreamer", "workshop_tools/Hammer", "hammer", true, 1),
          Trial("allegro", "heuristic", "workshop_tools/Hammer", "hammer", false, 1),
          Trial("shadow", "graspdreamer", "ycb/006_mustard_bottle", "pour", true, 0),
          Trial("shadow", "graspdreamer", "workshop_tools/File", "scrape", true, 1)};
}

TEST(PaperTables, TheDexLayoutGroupsObjectsByTheSuitesCategoriesWithAnAllColumn) {
  const std::string table = FormatPaperTable(DexTrials(), {}, Dex());
  const std::string header = table.substr(0, table.find('\n'));
  EXPECT_EQ(header,
            "| Hand | Method | Success (Kitchenware) | PIA (Kitchenware) | Intent (Kitchenware) | "
            "Success (Mechanic tool) | PIA (Mechanic tool) | Intent (Mechanic tool) | Success "
            "(Other) | PIA (Other) | Intent (Other) | Success (All) | PIA (All) | Intent (All) |");
  // allegro/graspdreamer: mugs 1 of 2 (PIA 50), hammer 1 of 1, no Other, 2 of 3 in all.
  EXPECT_THAT(table, HasSubstr("| allegro | graspdreamer | 50.0 | 50.0 | – | 100.0 | 100.0 | – | "
                               "– | – | – | 66.7 | 66.7 | – |"));
  EXPECT_THAT(table, HasSubstr("|  | heuristic | – | – | – | 0.0 | 100.0 | – |"));
  // The mustard bottle matches no pattern: Other.
  EXPECT_THAT(table, HasSubstr("| shadow | graspdreamer | – | – | – | 100.0 | 100.0 | – | 100.0 | "
                               "0.0 | – | 100.0 | 50.0 | – |"));
}

TEST(PaperTables, CellsCarryTheirCountsAndIntervalsOnRequest) {
  PaperTableOptions options = Dex();
  options.show_n = true;
  options.show_interval = true;
  const std::string table = FormatPaperTable(DexTrials(), {}, options);
  // Two (object, task) clusters, one held: the bootstrap interval spans 0 to 100 %.
  EXPECT_THAT(table, HasSubstr("| allegro | graspdreamer | 50.0 [0.0–100.0] (n=2) | 50.0 (n=2) |"));
}

TEST(PaperTables, TableOnePutsObjectGeneralizationBeforeTaskGeneralization) {
  PaperTableOptions options;
  options.layout = PaperLayout::kTaskGrasp;
  std::vector<TrialRecord> trials = {
      Trial("robotiq-2f85", "graspdreamer", "a", "cut", true, 1, "taskgrasp", "t/0"),
      Trial("robotiq-2f85", "graspdreamer", "b", "pour", false, 1, "taskgrasp", "o/0"),
      Trial("robotiq-2f85", "graspgpt", "b", "pour", true, 0, "taskgrasp", "o/0"),
      Trial("allegro", "heuristic", "mug", "drink", true, 1)};  // not TaskGrasp: left out
  const std::string table = FormatPaperTable(trials, {}, options);
  EXPECT_EQ(table.substr(0, table.find('\n')),
            "| Method | Success (Object generalization (o/0)) | PIA (Object generalization (o/0)) "
            "| Intent (Object generalization (o/0)) | Success (Task generalization (t/0)) | PIA "
            "(Task generalization (t/0)) | Intent (Task generalization (t/0)) |");
  EXPECT_THAT(table, HasSubstr("| graspgpt | 100.0 | 0.0 | – | – | – | – |"));
  EXPECT_THAT(table, Not(HasSubstr("heuristic")));
  options.layout = PaperLayout::kDex;
  EXPECT_THAT(FormatPaperTable(trials, {}, options), Not(HasSubstr("graspgpt")));
  trials.pop_back();
  EXPECT_THROW(FormatPaperTable(trials, {}, options), gd::results::ResultsError);
}

TEST(PaperTables, AblationRowsStartWithTheFullPipelineAndGeneratorRowsAreDemoSources) {
  std::vector<TrialRecord> trials = {
      Trial("allegro", "graspdreamer", "mug", "drink", false, 1, "mini", "mini",
            "no-contact-refinement", "clean"),
      Trial("allegro", "graspdreamer", "mug", "drink", true, 1, "mini", "mini", "full", "clean"),
      Trial("shadow", "graspdreamer", "mug", "drink", true, 1, "mini", "mini", "full",
            "scale-drift")};
  PaperTableOptions options;
  options.layout = PaperLayout::kAblation;
  const std::string ablation = FormatPaperTable(trials, {}, options);
  EXPECT_LT(ablation.find("| full |"), ablation.find("| no-contact-refinement |"));
  EXPECT_THAT(ablation, HasSubstr("Success (allegro)"));
  options.layout = PaperLayout::kGenerators;
  const std::string generators = FormatPaperTable(trials, {}, options);
  EXPECT_THAT(generators, HasSubstr("| Method | Demonstrations |"));
  EXPECT_THAT(generators, HasSubstr("|  | scale-drift | – | – | – | 100.0 | 100.0 | – |"));
}

// The figure's bars stand as high as their Success, in the colour of their
// label, in both formats.
TEST(PaperTables, TheAblationFiguresBarsAreAsHighAsTheirSuccess) {
  std::vector<TrialRecord> trials;
  for (const char* object : {"a", "b"}) {
    trials.push_back(
        Trial("allegro", "graspdreamer", object, "t", true, 1, "mini", "mini", "full"));
    trials.push_back(Trial("allegro", "graspdreamer", object, "t", object[0] == 'a', 1, "mini",
                           "mini", "contact=off"));
    trials.push_back(
        Trial("shadow", "graspdreamer", object, "t", false, 1, "mini", "mini", "full"));
  }
  PaperTableOptions options;
  options.layout = PaperLayout::kAblation;
  gd::testing::ScratchDir dir("figure");
  const auto bars = gd::results::WritePaperFigure(trials, {}, options, dir.path() / "f.png");
  ASSERT_EQ(bars.size(), 3u);  // shadow's contact=off has no trials
  const cv::Mat png = cv::imread((dir.path() / "f.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  auto pixel = [&](double x, double y) {
    return png.at<cv::Vec3b>(static_cast<int>(y), static_cast<int>(x));
  };
  const cv::Vec3b white(255, 255, 255);
  for (const auto& bar : bars) {
    const double expected = bar.label == "full" && bar.column == "allegro" ? 1
                            : bar.label == "contact=off"                   ? 0.5
                                                                           : 0;
    EXPECT_DOUBLE_EQ(bar.success, expected) << bar.label << " " << bar.column;
    EXPECT_NEAR(bar.height, 200 * expected, 1e-9);
    if (expected > 0) {  // filled, in colour (not black: away from the interval's line)
      const cv::Vec3b inside = pixel(bar.x + 2, bar.y + bar.height / 2);
      EXPECT_NE(inside, white);
      EXPECT_NE(inside, cv::Vec3b(0, 0, 0));
      EXPECT_EQ(pixel(bar.x + 2, bar.y - 6), white);
    }
  }
  EXPECT_NE(pixel(bars[0].x + 2, bars[0].y + 5),
            pixel(bars[1].x + 2, bars[1].y + bars[1].height - 5));
  gd::results::WritePaperFigure(trials, {}, options, dir.path() / "f.svg");
  EXPECT_THAT(gd::testing::ReadFile(dir.path() / "f.svg"), HasSubstr("<svg"));
  EXPECT_THROW(gd::results::WritePaperFigure(trials, {}, options, dir.path() / "f.jpg"),
               gd::results::ResultsError);
}

// Each layout's LaTeX, in a document with booktabs, compiles with pdflatex.
TEST(PaperTables, EveryLayoutsLatexCompilesWithPdflatex) {
  ASSERT_EQ(std::system("command -v pdflatex >/dev/null"), 0)
      << "pdflatex not found: scripts/setup.sh installs texlive-latex-recommended";
  std::vector<TrialRecord> trials = DexTrials();
  trials.push_back(
      Trial("robotiq-2f85", "graspdreamer", "a_b", "cut", true, 1, "taskgrasp", "t/0"));
  trials.push_back(Trial("robotiq-2f85", "graspdreamer", "a_b", "cut", true, 1, "taskgrasp", "o/0",
                         "full", "x&y"));
  gd::testing::ScratchDir dir("latex");
  std::string body;
  for (PaperLayout layout : {PaperLayout::kTaskGrasp, PaperLayout::kDex, PaperLayout::kAblation,
                             PaperLayout::kGenerators}) {
    PaperTableOptions options = Dex(TableFormat::kLatex);
    options.layout = layout;
    options.show_n = options.show_interval = true;
    const std::string table = FormatPaperTable(trials, {}, options);
    // Every line of the body has as many cells as the column spec.
    const std::string spec = table.substr(16, table.find('}', 16) - 16);
    for (size_t at = table.find("\\midrule\n");
         (at = table.find(" \\\\\n", at + 1)) != std::string::npos;) {
      const size_t start = table.rfind('\n', at) + 1;
      const std::string line = table.substr(start, at - start);
      if (line.rfind("\\bottomrule", 0) == 0) break;
      size_t cells = 1;
      for (size_t i = 0; i < line.size(); ++i)
        cells += line[i] == '&' && (i == 0 || line[i - 1] != '\\');
      EXPECT_EQ(cells, spec.size()) << line;
    }
    body += table + "\n\\bigskip\n";
  }
  gd::testing::WriteFile(dir.path() / "tables.tex",
                         "\\documentclass{article}\n\\usepackage[landscape]{geometry}\n"
                         "\\usepackage{booktabs}\n\\begin{document}\n\\tiny\n" +
                             body + "\\end{document}\n");
  const std::string command = fmt::format(
      "cd '{}' && pdflatex -interaction=nonstopmode -halt-on-error tables.tex > log.txt 2>&1",
      dir.path().string());
  EXPECT_EQ(std::system(command.c_str()), 0) << gd::testing::ReadFile(dir.path() / "log.txt");
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "tables.pdf"));
}

}  // namespace
