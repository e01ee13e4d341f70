#pragma once

// The seed paper's tables from a run's trials (docs/reports.md):
//  - taskgrasp (Table I): methods down; Object generalization (o/k) and Task
//    generalization (t/k) across, each {Success, PIA, Intent};
//  - dex (Table II): hands, then methods, down; category groups across (a
//    suite's `categories` map of object-code patterns), then All;
//  - ablation: the variants of each method down; hands across;
//  - generators: each method's demonstration sources (`demos`) down; hands across;
//  - manipulation (Table IV): (hand, method, demos, task) down, each with
//    an "all tasks" row; trials and the counts that passed each stage
//    (generation, grasp, manipulation) across, then Success.
// Every cell can carry its trial count and 95 % interval. Statistics are
// Summarize's: success over all trials with the cluster bootstrap over
// (object, task) pairs, PIA and Intent means.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "results/rating.h"
#include "results/summary.h"
#include "results/tables.h"
#include "results/trial_record.h"

namespace gd::results {

enum class PaperLayout { kTaskGrasp, kDex, kAblation, kGenerators, kManipulation };

// "taskgrasp", "dex", "ablation", "generators", "manipulation"; throws
// ResultsError otherwise.
PaperLayout ParsePaperLayout(std::string_view text);

struct PaperTableOptions {
  PaperLayout layout = PaperLayout::kDex;
  TableFormat format = TableFormat::kMarkdown;  // md or tex
  bool show_n = false;                          // each cell: "(n=12)" after its value
  bool show_interval = false;                   // Success and Intent cells: their 95 % interval
  // dex: the column groups, in order, each a name and the object-code
  // patterns (fnmatch: `workshop_tools/*`) of its objects; an object no
  // group matches goes to "Other". Empty: one group per benchmark split.
  std::vector<std::pair<std::string, std::vector<std::string>>> categories;
};

// The layout's table of `records` (all of a run's trials; the layout picks
// its benchmarks: taskgrasp the TaskGrasp kinds, the others the rest).
// Throws ResultsError when no trial fits the layout, or for a format other
// than md or tex.
std::string FormatPaperTable(const std::vector<TrialRecord>& records,
                             const std::vector<Rating>& ratings, const PaperTableOptions& options);

// One bar of a figure: its panel (row group), label (variant or demos),
// column (hand), Success with its 95 % interval (fractions) and where it was
// drawn (pixels from the top left).
struct FigureBar {
  std::string panel, label, column;
  double success = 0, low = 0, high = 0;
  double x = 0, y = 0, width = 0, height = 0;
};

// The ablation figure: for the ablation or generators layout, one panel per
// row group (a method), the hands along x, a bar per row label with its 95 %
// interval, a legend; drawn with cairo as SVG or PNG by `path`'s extension.
// Returns the bars drawn. Throws ResultsError for another layout or
// extension, or a file that cannot be written.
std::vector<FigureBar> WritePaperFigure(const std::vector<TrialRecord>& records,
                                        const std::vector<Rating>& ratings,
                                        const PaperTableOptions& options,
                                        const std::filesystem::path& path);

}  // namespace gd::results
