#include "results/paper_tables.h"

#include <fmt/format.h>
#include <fnmatch.h>

#include <algorithm>
#include <map>
#include <set>

#include "results/error.h"

namespace gd::results {
namespace {

using Json = nlohmann::ordered_json;

bool IsTaskGrasp(const TrialRecord& r) {
  return r.benchmark == "taskgrasp" || r.benchmark == "mini-taskgrasp";
}

std::string MethodLabel(const TrialRecord& r) {
  std::string label = r.method;
  if (!r.variant.empty() && r.variant != "full") label += ", " + r.variant;
  if (!r.demos.empty()) label += ", demos=" + r.demos;
  return label;
}

std::string SplitTitle(const std::string& split) {
  if (split.rfind("o/", 0) == 0) return "Object generalization (" + split + ")";
  if (split.rfind("t/", 0) == 0) return "Task generalization (" + split + ")";
  return split;
}

std::string CategoryOf(const TrialRecord& r, const PaperTableOptions& options) {
  if (options.categories.empty()) return r.split.empty() ? r.benchmark : r.split;
  for (const auto& [group, patterns] : options.categories)
    for (const std::string& pattern : patterns)
      if (fnmatch(pattern.c_str(), r.object.c_str(), 0) == 0) return group;
  return "Other";
}

// Where a trial goes: (row group, row label, column); the layout's header
// names for the group and label columns.
struct Placement {
  std::string group, label, column;
};

struct Headers {
  std::string group, label;
};

Headers HeadersOf(PaperLayout layout) {
  switch (layout) {
    case PaperLayout::kTaskGrasp:
      return {"", "Method"};
    case PaperLayout::kDex:
      return {"Hand", "Method"};
    case PaperLayout::kAblation:
      return {"Method", "Variant"};
    case PaperLayout::kGenerators:
      return {"Method", "Demonstrations"};
  }
  return {};
}

std::vector<Placement> Place(const TrialRecord& r, const PaperTableOptions& options,
                             bool several_hands) {
  switch (options.layout) {
    case PaperLayout::kTaskGrasp:
      return {
          {"", MethodLabel(r) + (several_hands ? " (" + r.hand + ")" : ""), SplitTitle(r.split)}};
    case PaperLayout::kDex:
      return {{r.hand, MethodLabel(r), CategoryOf(r, options)}, {r.hand, MethodLabel(r), "All"}};
    case PaperLayout::kAblation:
      return {{r.method + (r.demos.empty() ? "" : ", demos=" + r.demos),
               r.variant.empty() ? "full" : r.variant, r.hand}};
    case PaperLayout::kGenerators:
      return {{r.method + (r.variant.empty() || r.variant == "full" ? "" : ", " + r.variant),
               r.demos.empty() ? "(none)" : r.demos, r.hand}};
  }
  return {};
}

// The order of the columns: the category map's, TaskGrasp's object
// generalization before task generalization, else sorted; All last.
std::vector<std::string> ColumnOrder(const std::set<std::string>& columns,
                                     const PaperTableOptions& options) {
  std::vector<std::string> order;
  for (const auto& [group, patterns] : options.categories)
    if (columns.count(group)) order.push_back(group);
  for (const char* prefix : {"Object generalization", "Task generalization", ""})
    for (const std::string& c : columns)
      if (c != "All" && c.rfind(prefix, 0) == 0 &&
          std::find(order.begin(), order.end(), c) == order.end())
        order.push_back(c);
  if (columns.count("All")) order.push_back("All");
  return order;
}

struct Table {
  Headers headers;
  std::vector<std::string> columns;
  // group -> label -> column -> summary row
  std::map<std::string, std::map<std::string, std::map<std::string, Json>>> cells;
  std::vector<std::pair<std::string, std::vector<std::string>>> rows;  // groups and their labels
};

Table Build(const std::vector<TrialRecord>& records, const std::vector<Rating>& ratings,
            const PaperTableOptions& options) {
  const bool taskgrasp = options.layout == PaperLayout::kTaskGrasp;
  std::vector<const TrialRecord*> chosen;
  std::set<std::string> hands;
  for (const TrialRecord& r : records) {
    if (IsTaskGrasp(r) != taskgrasp) continue;
    chosen.push_back(&r);
    hands.insert(r.hand);
  }
  if (chosen.empty()) {
    throw ResultsError(taskgrasp ? "no trial fits the taskgrasp layout: the run has no taskgrasp "
                                   "or mini-taskgrasp trials"
                                 : "no trial fits this layout: the run has only TaskGrasp trials "
                                   "(use --layout taskgrasp)");
  }
  // Summarize groups on the record's own keys: the placement is written into them.
  std::vector<TrialRecord> placed;
  for (const TrialRecord* r : chosen) {
    for (const Placement& p : Place(*r, options, hands.size() > 1)) {
      TrialRecord copy = *r;
      copy.benchmark = p.group;
      copy.method = p.label;
      copy.split = p.column;
      placed.push_back(std::move(copy));
    }
  }
  const Json summary = Summarize(placed, SummaryMeta{}, {"benchmark", "method", "split"}, ratings);
  Table table;
  table.headers = HeadersOf(options.layout);
  std::set<std::string> columns;
  for (const Json& row : summary["rows"]) {
    const std::string group = row["benchmark"], label = row["method"], column = row["split"];
    table.cells[group][label][column] = row;
    columns.insert(column);
  }
  table.columns = ColumnOrder(columns, options);
  for (const auto& [group, labels] : table.cells) {
    std::vector<std::string> ordered;
    for (const auto& [label, unused] : labels) ordered.push_back(label);
    // The full pipeline first, then its ablations.
    std::stable_partition(ordered.begin(), ordered.end(),
                          [](const std::string& l) { return l == "full"; });
    table.rows.emplace_back(group, ordered);
  }
  return table;
}

// Success, PIA, Intent of one summary row; `dash` for null and in intervals.
std::vector<std::string> Cells(const Json* row, const PaperTableOptions& options,
                               const std::string& dash) {
  std::vector<std::string> cells(3, dash);
  if (!row) return cells;
  auto value = [&](const char* key) { return row->contains(key) ? (*row)[key] : Json(nullptr); };
  auto percent = [](const Json& v) { return fmt::format("{:.1f}", 100 * v.get<double>()); };
  const std::string n = options.show_n ? fmt::format(" (n={})", value("n").dump()) : "";
  if (const Json s = value("success"); !s.is_null()) {
    cells[0] = percent(s);
    if (const Json ci = value("success_ci95"); options.show_interval && ci.is_array())
      cells[0] += fmt::format(" [{}{}{}]", percent(ci[0]), dash, percent(ci[1]));
    cells[0] += n;
  }
  if (const Json p = value("pia"); !p.is_null()) cells[1] = percent(p) + n;
  if (const Json i = value("intent"); !i.is_null()) {
    cells[2] = fmt::format("{:.2f}", i.get<double>());
    if (const Json ci = value("intent_ci95"); options.show_interval && ci.is_array())
      cells[2] += fmt::format(" [{:.2f}{}{:.2f}]", ci[0].get<double>(), dash, ci[1].get<double>());
    cells[2] += n;
  }
  return cells;
}

const Json* Find(const Table& t, const std::string& group, const std::string& label,
                 const std::string& column) {
  const auto& row = t.cells.at(group).at(label);
  const auto it = row.find(column);
  return it == row.end() ? nullptr : &it->second;
}

const std::vector<std::string> kMetrics = {"Success", "PIA", "Intent"};

std::string Markdown(const Table& t, const PaperTableOptions& options) {
  const bool grouped = !t.headers.group.empty();
  std::string header =
      "|" + (grouped ? " " + t.headers.group + " |" : "") + " " + t.headers.label + " |";
  std::string rule = std::string(grouped ? "| :--- " : "") + "| :--- |";
  for (const std::string& column : t.columns) {
    for (const std::string& metric : kMetrics) {
      header += fmt::format(" {} ({}) |", metric, column);
      rule += " ---: |";
    }
  }
  std::string out = header + "\n" + rule + "\n";
  for (const auto& [group, labels] : t.rows) {
    for (size_t i = 0; i < labels.size(); ++i) {
      out += "|" + (grouped ? " " + (i == 0 ? group : std::string()) + " |" : "") + " " +
             labels[i] + " |";
      for (const std::string& column : t.columns)
        for (const std::string& cell : Cells(Find(t, group, labels[i], column), options, "–"))
          out += " " + cell + " |";
      out += "\n";
    }
  }
  return out;
}

std::string EscapeLatex(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::string("&%$#_{}").find(c) != std::string::npos) {
      out += '\\';
      out += c;
    } else if (c == '~') {
      out += "\\textasciitilde{}";
    } else if (c == '^') {
      out += "\\textasciicircum{}";
    } else if (c == '\\') {
      out += "\\textbackslash{}";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Latex(const Table& t, const PaperTableOptions& options) {
  const bool grouped = !t.headers.group.empty();
  const int lead = grouped ? 2 : 1;
  std::string out = "\\begin{tabular}{" + std::string(lead, 'l');
  for (size_t i = 0; i < t.columns.size(); ++i) out += "ccc";
  out += "}\n\\toprule\n" + std::string(grouped ? " &" : "");
  std::string rules;
  int first = lead + 1;
  for (const std::string& column : t.columns) {
    out += fmt::format(" & \\multicolumn{{3}}{{c}}{{{}}}", EscapeLatex(column));
    rules += fmt::format("\\cmidrule(lr){{{}-{}}}", first, first + 2);
    first += 3;
  }
  out += " \\\\\n" + rules + "\n" + (grouped ? EscapeLatex(t.headers.group) + " & " : "") +
         EscapeLatex(t.headers.label);
  for (size_t i = 0; i < t.columns.size(); ++i)
    for (const std::string& metric : kMetrics) out += " & " + metric;
  out += " \\\\\n\\midrule\n";
  for (size_t g = 0; g < t.rows.size(); ++g) {
    const auto& [group, labels] = t.rows[g];
    if (g > 0 && grouped) out += "\\midrule\n";
    for (size_t i = 0; i < labels.size(); ++i) {
      // The group's name on its first line only: Debian bookworm's
      // texlive-latex-recommended has booktabs but not multirow.
      if (grouped) out += (i == 0 ? EscapeLatex(group) : std::string()) + " & ";
      out += EscapeLatex(labels[i]);
      for (const std::string& column : t.columns)
        for (const std::string& cell : Cells(Find(t, group, labels[i], column), options, "--"))
          out += " & " + EscapeLatex(cell);
      out += " \\\\\n";
    }
  }
  return out + "\\bottomrule\n\\end{tabular}\n";
}

}  // namespace

PaperLayout ParsePaperLayout(std::string_view text) {
  if (text == "taskgrasp") return PaperLayout::kTaskGrasp;
  if (text == "dex") return PaperLayout::kDex;
  if (text == "ablation") return PaperLayout::kAblation;
  if (text == "generators") return PaperLayout::kGenerators;
  throw ResultsError("layout '" + std::string(text) +
                     "' is not one of taskgrasp, dex, ablation, generators");
}

std::string FormatPaperTable(const std::vector<TrialRecord>& records,
                             const std::vector<Rating>& ratings, const PaperTableOptions& options) {
  if (options.format != TableFormat::kMarkdown && options.format != TableFormat::kLatex)
    throw ResultsError("a paper layout is written as md or tex");
  const Table table = Build(records, ratings, options);
  return options.format == TableFormat::kLatex ? Latex(table, options) : Markdown(table, options);
}

}  // namespace gd::results
