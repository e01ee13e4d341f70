#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace gd::results {

enum class TableFormat { kMarkdown, kLatex, kCsv, kJson };

// What the md/tex column groups are: (benchmark, split), hands in the row
// labels; or hands, as the seed paper's Tables I and II, (benchmark/split)
// in the row labels when there are several.
enum class TableColumns { kBySplit, kByHand };

// Text for a Markdown cell ('|' escaped), for LaTeX (its special
// characters) and for HTML text and attribute values (& < > " ').
std::string EscapeMarkdown(const std::string& text);
std::string EscapeLatex(const std::string& text);
std::string EscapeHtml(const std::string& text);

// "md", "tex", "csv", "json"; throws ResultsError naming the text otherwise.
TableFormat ParseTableFormat(std::string_view text);

// A summary (see Summarize) as a table shaped like the seed paper's:
//  - md, tex: one line per method, labelled "method[, variant][, key=value] (hand)"
//    from the row's grouping keys other than benchmark and split (variant left
//    out when "full" or empty, other keys when empty); for each split (prefixed
//    "benchmark/" when there are several benchmarks) the columns Success, n,
//    PIA, Intent, and Human PIA when some row has pia_human (a survey was
//    ingested). n is the trials, the (object, task) clusters in brackets and
//    the trials in error after them ("33 (11)", "33 (11) 2 err").
//    Success, PIA and Human PIA are percentages with one decimal, Success with
//    its 95 % interval, "71.3 (65.0–76.0)"; Intent is the 1-5 mean with two
//    decimals, with its interval when the row has intent_ci95; a null or
//    missing value is "–" ("--" in LaTeX). LaTeX is a booktabs tabular with
//    one \cmidrule per split.
//  - csv: a header line, then one line per summary row: its grouping keys, n,
//    n_failed, n_diverged, n_clusters, success, success_ci95_lo, success_ci95_hi, pia, intent,
//    penetration_max_mm, physics_success, intent_ci95_lo, intent_ci95_hi,
//    pia_human, pia_human_ci95_lo, pia_human_ci95_hi as plain numbers
//    (fractions), empty for null.
//  - json: the rows array.
// No format shows seconds_per_trial, so tables of equal runs are equal text.
// Throws ResultsError when `summary` has no rows array.
std::string FormatTable(const nlohmann::ordered_json& summary, TableFormat format,
                        TableColumns columns = TableColumns::kBySplit);

}  // namespace gd::results
