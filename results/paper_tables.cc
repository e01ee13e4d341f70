#include "results/paper_tables.h"

#include <cairo.h>
#include <fmt/format.h>
#include <fnmatch.h>

#include <algorithm>
#include <map>
#include <set>

#include "results/cairo_file.h"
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
    case PaperLayout::kManipulation:  // ManipulationTable's own
      break;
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
    case PaperLayout::kManipulation:
      break;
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

// The Okabe-Ito palette (colour-blind safe), one colour per row label.
constexpr double kPalette[][3] = {{0.902, 0.624, 0.0},   {0.337, 0.706, 0.914}, {0.0, 0.620, 0.451},
                                  {0.941, 0.894, 0.259}, {0.0, 0.447, 0.698},   {0.835, 0.369, 0.0},
                                  {0.800, 0.475, 0.655}, {0.3, 0.3, 0.3}};

struct FigureGeometry {
  double bar = 22, gap = 28, left = 70, right = 20, legend = 230, top = 34, plot = 200, bottom = 46;
};

// Lays the bars out and, with a context, draws them.
std::vector<FigureBar> DrawFigure(const Table& t, cairo_t* cr, double* width, double* height) {
  const FigureGeometry g;
  size_t labels = 0;
  std::vector<std::string> all_labels;
  for (const auto& [group, row_labels] : t.rows) {
    labels = std::max(labels, row_labels.size());
    for (const std::string& l : row_labels)
      if (std::find(all_labels.begin(), all_labels.end(), l) == all_labels.end())
        all_labels.push_back(l);
  }
  const double cluster = labels * g.bar + g.gap;
  const double panel = g.top + g.plot + g.bottom;
  *width = g.left + t.columns.size() * cluster + g.right + g.legend;
  *height = t.rows.size() * panel + 10;
  std::vector<FigureBar> bars;
  auto text = [&](double x, double y, const std::string& s, double size, bool centred) {
    if (!cr) return;
    cairo_set_font_size(cr, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    cairo_move_to(cr, centred ? x - e.width / 2 - e.x_bearing : x, y);
    cairo_show_text(cr, s.c_str());
  };
  if (cr) {
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  for (size_t p = 0; p < t.rows.size(); ++p) {
    const auto& [group, row_labels] = t.rows[p];
    const double y0 = p * panel + g.top, y_base = y0 + g.plot;
    if (cr) {
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(g.left, y0 - 12, group, 14, false);
      cairo_set_line_width(cr, 1);
      for (int k = 0; k <= 4; ++k) {  // 0, 25, 50, 75, 100 %
        const double y = y_base - g.plot * k / 4.0;
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
        cairo_move_to(cr, g.left, y);
        cairo_line_to(cr, g.left + t.columns.size() * cluster, y);
        cairo_stroke(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        text(g.left - 36, y + 4, fmt::format("{}%", 25 * k), 11, false);
      }
      cairo_save(cr);
      cairo_move_to(cr, 16, y_base - g.plot / 2 + 24);
      cairo_rotate(cr, -M_PI / 2);
      cairo_set_font_size(cr, 12);
      cairo_show_text(cr, "Success");
      cairo_restore(cr);
    }
    for (size_t c = 0; c < t.columns.size(); ++c) {
      const double x0 = g.left + c * cluster + g.gap / 2;
      if (cr) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        text(x0 + labels * g.bar / 2, y_base + 18, t.columns[c], 12, true);
      }
      for (size_t i = 0; i < row_labels.size(); ++i) {
        const Json* row = Find(t, group, row_labels[i], t.columns[c]);
        if (!row || !row->contains("success") || (*row)["success"].is_null()) continue;
        FigureBar b;
        b.panel = group;
        b.label = row_labels[i];
        b.column = t.columns[c];
        b.success = (*row)["success"].get<double>();
        const Json ci = row->contains("success_ci95") ? (*row)["success_ci95"] : Json();
        b.low = ci.is_array() ? ci[0].get<double>() : b.success;
        b.high = ci.is_array() ? ci[1].get<double>() : b.success;
        b.x = x0 + i * g.bar;
        b.width = g.bar - 4;
        b.height = g.plot * b.success;
        b.y = y_base - b.height;
        bars.push_back(b);
        if (!cr) continue;
        const size_t colour =
            std::find(all_labels.begin(), all_labels.end(), b.label) - all_labels.begin();
        const double* rgb = kPalette[colour % std::size(kPalette)];
        cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
        cairo_rectangle(cr, b.x, b.y, b.width, b.height);
        cairo_fill(cr);
        const double xm = b.x + b.width / 2;
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1.2);
        cairo_move_to(cr, xm, y_base - g.plot * b.low);
        cairo_line_to(cr, xm, y_base - g.plot * b.high);
        for (double v : {b.low, b.high}) {
          cairo_move_to(cr, xm - 4, y_base - g.plot * v);
          cairo_line_to(cr, xm + 4, y_base - g.plot * v);
        }
        cairo_stroke(cr);
      }
    }
  }
  if (cr) {
    const double x = *width - g.legend + 10;
    for (size_t i = 0; i < all_labels.size(); ++i) {
      const double* rgb = kPalette[i % std::size(kPalette)];
      cairo_set_source_rgb(cr, rgb[0], rgb[1], rgb[2]);
      cairo_rectangle(cr, x, g.top + 18 * i, 12, 12);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0, 0, 0);
      text(x + 18, g.top + 18 * i + 11, all_labels[i], 12, false);
    }
  }
  return bars;
}

}  // namespace

std::vector<FigureBar> WritePaperFigure(const std::vector<TrialRecord>& records,
                                        const std::vector<Rating>& ratings,
                                        const PaperTableOptions& options,
                                        const std::filesystem::path& path) {
  if (options.layout != PaperLayout::kAblation && options.layout != PaperLayout::kGenerators)
    throw ResultsError("a figure is drawn for the ablation or generators layout");
  const Table table = Build(records, ratings, options);
  double width = 0, height = 0;
  DrawFigure(table, nullptr, &width, &height);
  std::vector<FigureBar> bars;
  WriteCairoFile(path, width, height,
                 [&](cairo_t* cr) { bars = DrawFigure(table, cr, &width, &height); });
  return bars;
}

namespace {

// Table IV: a row per (hand, demonstrations, task) and an "all tasks" row
// after each (hand, demonstrations); the stages as counts of the row's
// trials that passed them, every trial counted (a trial whose method gave no
// plan passed none, an error none either).
std::string ManipulationTable(const std::vector<TrialRecord>& records,
                              const PaperTableOptions& options) {
  struct Counts {
    int trials = 0, errors = 0, generation = 0, grasp = 0, manipulation = 0;
    void Add(const TrialRecord& r) {
      auto passed = [&r](const char* stage) {
        const auto it = r.metrics.find(stage);
        return it != r.metrics.end() && it->second == 1;
      };
      ++trials;
      errors += r.status == TrialStatus::kError;
      generation += passed("stage_generation");
      grasp += passed("stage_grasp");
      manipulation += passed("stage_manipulation");
    }
  };
  std::map<std::tuple<std::string, std::string, std::string>, std::map<std::string, Counts>> rows;
  for (const TrialRecord& r : records) {
    if (r.benchmark != "manipulation" && r.split != "manipulation") continue;
    const std::string method =
        r.method + (r.variant.empty() || r.variant == "full" ? "" : ", " + r.variant);
    rows[{r.hand, method, r.demos.empty() ? "(none)" : r.demos}][r.task].Add(r);
  }
  if (rows.empty())
    throw ResultsError("layout manipulation: the run has no trial of a manipulation benchmark");
  const bool tex = options.format == TableFormat::kLatex;
  auto esc = [tex](const std::string& text) {
    return tex ? EscapeLatex(text) : EscapeMarkdown(text);
  };
  std::string out;
  const std::vector<std::string> header = {"Hand",  "Method",       "Demonstrations",
                                           "Task",  "Trials",       "Generation",
                                           "Grasp", "Manipulation", "Success (%)"};
  if (tex) {
    out += "\\begin{tabular}{llll" + std::string(5, 'r') + "}\n\\toprule\n";
    for (size_t i = 0; i < header.size(); ++i) out += (i ? " & " : "") + header[i];
    out += " \\\\\n\\midrule\n";
  } else {
    out += "| " + fmt::format("{}", fmt::join(header, " | ")) + " |\n";
    out += "| :--- | :--- | :--- | :--- | ---: | ---: | ---: | ---: | ---: |\n";
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::vector<std::string> escaped;
    for (const std::string& c : cells) escaped.push_back(esc(c));
    out += tex ? fmt::format("{} \\\\\n", fmt::join(escaped, " & "))
               : fmt::format("| {} |\n", fmt::join(escaped, " | "));
  };
  auto cells = [&](const std::string& hand, const std::string& method, const std::string& demos,
                   const std::string& task, const Counts& c) {
    std::vector<std::string> row = {
        hand, method, demos, task,
        c.errors ? fmt::format("{} ({} errors)", c.trials, c.errors) : std::to_string(c.trials)};
    for (int n : {c.generation, c.grasp, c.manipulation})
      row.push_back(fmt::format("{}/{}", n, c.trials));
    row.push_back(fmt::format("{:.1f}", 100.0 * c.manipulation / c.trials));
    line(row);
  };
  for (const auto& [key, tasks] : rows) {
    const auto& [hand, method, demos] = key;
    Counts all;
    for (const auto& [task, counts] : tasks) {
      cells(hand, method, demos, task, counts);
      all.trials += counts.trials, all.errors += counts.errors;
      all.generation += counts.generation, all.grasp += counts.grasp;
      all.manipulation += counts.manipulation;
    }
    cells(hand, method, demos, "all tasks", all);
  }
  if (tex) out += "\\bottomrule\n\\end{tabular}\n";
  return out;
}

}  // namespace

PaperLayout ParsePaperLayout(std::string_view text) {
  if (text == "taskgrasp") return PaperLayout::kTaskGrasp;
  if (text == "dex") return PaperLayout::kDex;
  if (text == "ablation") return PaperLayout::kAblation;
  if (text == "generators") return PaperLayout::kGenerators;
  if (text == "manipulation") return PaperLayout::kManipulation;
  throw ResultsError("layout '" + std::string(text) +
                     "' is not one of taskgrasp, dex, ablation, generators, manipulation");
}

std::string FormatPaperTable(const std::vector<TrialRecord>& records,
                             const std::vector<Rating>& ratings, const PaperTableOptions& options) {
  if (options.format != TableFormat::kMarkdown && options.format != TableFormat::kLatex)
    throw ResultsError("a paper layout is written as md or tex");
  if (options.layout == PaperLayout::kManipulation) return ManipulationTable(records, options);
  const Table table = Build(records, ratings, options);
  return options.format == TableFormat::kLatex ? Latex(table, options) : Markdown(table, options);
}

}  // namespace gd::results
