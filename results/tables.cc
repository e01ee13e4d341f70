#include "results/tables.h"

#include <fmt/format.h>

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "results/error.h"

namespace gd::results {
namespace {

using Json = nlohmann::ordered_json;
using Column = std::pair<std::string, std::string>;  // (benchmark, split)

// A row's grouping keys are the fields before "n" (Summarize writes them first).
std::vector<std::string> GroupKeys(const Json& row) {
  std::vector<std::string> keys;
  for (const auto& [key, value] : row.items()) {
    if (key == "n") break;
    keys.push_back(key);
  }
  return keys;
}

// A field of a row, null when absent: summaries may come from older or hand-edited files.
Json Value(const Json& row, const std::string& key) {
  return row.contains(key) ? row[key] : Json(nullptr);
}

std::string Field(const Json& row, const std::string& key) {
  return row.contains(key) ? row[key].get<std::string>() : std::string();
}

// `in_columns`: the keys the columns show, left out of the label; the other
// of hand and (benchmark/split) goes in brackets.
std::string Label(const Json& row, TableColumns columns, bool several_splits) {
  std::string label = Field(row, "method");
  const std::string variant = Field(row, "variant");
  if (!variant.empty() && variant != "full") label += ", " + variant;
  for (const std::string& key : GroupKeys(row)) {
    if (key == "benchmark" || key == "split" || key == "hand" || key == "method" ||
        key == "variant" || Field(row, key).empty()) {
      continue;
    }
    label += ", " + key + "=" + Field(row, key);
  }
  if (columns == TableColumns::kBySplit) {
    if (const std::string hand = Field(row, "hand"); !hand.empty()) label += " (" + hand + ")";
  } else if (several_splits) {
    const std::string split = Field(row, "split");
    label += " (" + Field(row, "benchmark") + (split.empty() ? "" : "/" + split) + ")";
  }
  return label;
}

// The md/tex layout: methods down, (benchmark, split) column groups across.
struct Grid {
  struct Line {
    std::string label;
    std::map<Column, const Json*> cells;
  };
  std::set<Column> columns;
  std::set<std::string> benchmarks;
  std::map<std::vector<std::string>, Line> lines;  // by the row's other grouping keys
  // A "Human PIA" column once a survey was ingested (some row has pia_human).
  bool human_pia = false;

  Grid(const Json& rows, TableColumns layout) {
    std::set<Column> splits;
    for (const Json& row : rows) splits.insert({Field(row, "benchmark"), Field(row, "split")});
    for (const Json& row : rows) {
      human_pia = human_pia || !Value(row, "pia_human").is_null();
      const bool by_hand = layout == TableColumns::kByHand;
      const Column column = by_hand ? Column{"", Field(row, "hand")}
                                    : Column{Field(row, "benchmark"), Field(row, "split")};
      std::vector<std::string> identity;
      for (const std::string& key : GroupKeys(row)) {
        const bool shown = by_hand ? key == "hand" : key == "benchmark" || key == "split";
        if (!shown) identity.push_back(Field(row, key));
      }
      Line& line = lines[identity];
      line.label = Label(row, layout, splits.size() > 1);
      line.cells[column] = &row;
      columns.insert(column);
      benchmarks.insert(column.first);
    }
  }

  std::string Title(const Column& column) const {
    if (benchmarks.size() < 2) return column.second;
    return column.second.empty() ? column.first : column.first + "/" + column.second;
  }
  // One column group without a name needs no group header.
  bool Unnamed() const { return columns.size() == 1 && Title(*columns.begin()).empty(); }

  std::vector<std::string> Metrics() const {
    std::vector<std::string> metrics = {"Success", "n", "PIA", "Intent"};
    if (human_pia) metrics.push_back("Human PIA");
    return metrics;
  }
};

// The cells of a (method, split): Success, n, PIA, Intent (with its interval
// once rated by humans), and Human PIA when `human_pia`; `dash` (the format's
// en dash) for null and between the interval's bounds. n is the trials with
// the (object, task) clusters in brackets, and the trials in error, which
// leave the row incomplete, after them: "33 (11)", "33 (11) 2 err".
std::vector<std::string> Cells(const Json* row, std::string_view dash, bool human_pia) {
  std::vector<std::string> cells(human_pia ? 5 : 4, std::string(dash));
  if (!row) return cells;
  auto percent = [](const Json& v) { return fmt::format("{:.1f}", 100 * v.get<double>()); };
  const Json success = Value(*row, "success"), ci = Value(*row, "success_ci95"),
             pia = Value(*row, "pia"), intent = Value(*row, "intent");
  if (!success.is_null()) {
    cells[0] = ci.is_array() && ci.size() == 2 ? fmt::format("{} ({}{}{})", percent(success),
                                                             percent(ci[0]), dash, percent(ci[1]))
                                               : percent(success);
  }
  if (const Json n = Value(*row, "n"); n.is_number()) {
    cells[1] = n.dump();
    if (const Json clusters = Value(*row, "n_clusters"); clusters.is_number())
      cells[1] += " (" + clusters.dump() + ")";
    if (const Json errors = Value(*row, "n_failed"); errors.is_number() && errors.get<int>() > 0)
      cells[1] += " " + errors.dump() + " err";
  }
  if (!pia.is_null()) cells[2] = percent(pia);
  if (!intent.is_null()) {
    const Json intent_ci = Value(*row, "intent_ci95");
    cells[3] = intent_ci.is_array() && intent_ci.size() == 2
                   ? fmt::format("{:.2f} ({:.2f}{}{:.2f})", intent.get<double>(),
                                 intent_ci[0].get<double>(), dash, intent_ci[1].get<double>())
                   : fmt::format("{:.2f}", intent.get<double>());
  }
  if (human_pia && !Value(*row, "pia_human").is_null()) {
    cells[4] = percent(Value(*row, "pia_human"));
  }
  return cells;
}

std::string Markdown(const Grid& grid) {
  std::string header = "| Method |", rule = "| :--- |";
  for (const Column& column : grid.columns) {
    const std::string title = EscapeMarkdown(grid.Title(column));
    for (const std::string& metric : grid.Metrics()) {
      header +=
          title.empty() ? fmt::format(" {} |", metric) : fmt::format(" {} ({}) |", metric, title);
      rule += " ---: |";
    }
  }
  std::string out = header + "\n" + rule + "\n";
  for (const auto& [identity, line] : grid.lines) {
    out += "| " + EscapeMarkdown(line.label) + " |";
    for (const Column& column : grid.columns) {
      const auto it = line.cells.find(column);
      for (const std::string& cell :
           Cells(it == line.cells.end() ? nullptr : it->second, "–", grid.human_pia)) {
        out += " " + cell + " |";
      }
    }
    out += "\n";
  }
  return out;
}

std::string Latex(const Grid& grid) {
  std::string spec = "l";
  const size_t width = grid.Metrics().size();
  for (size_t i = 0; i < grid.columns.size(); ++i) spec += std::string(width, 'c');
  std::string out = "\\begin{tabular}{" + spec + "}\n\\toprule\n";
  if (!grid.Unnamed()) {
    std::string groups, rules;
    int first = 2;
    for (const Column& column : grid.columns) {
      groups +=
          fmt::format(" & \\multicolumn{{{}}}{{c}}{{{}}}", width, EscapeLatex(grid.Title(column)));
      rules += fmt::format("{}\\cmidrule(lr){{{}-{}}}", rules.empty() ? "" : " ", first,
                           first + width - 1);
      first += static_cast<int>(width);
    }
    out += groups + " \\\\\n" + rules + "\n";
  }
  out += "Method";
  for (size_t i = 0; i < grid.columns.size(); ++i) {
    for (const std::string& metric : grid.Metrics()) out += " & " + metric;
  }
  out += " \\\\\n\\midrule\n";
  for (const auto& [identity, line] : grid.lines) {
    out += EscapeLatex(line.label);
    for (const Column& column : grid.columns) {
      const auto it = line.cells.find(column);
      for (const std::string& cell :
           Cells(it == line.cells.end() ? nullptr : it->second, "--", grid.human_pia)) {
        out += " & " + cell;
      }
    }
    out += " \\\\\n";
  }
  return out + "\\bottomrule\n\\end{tabular}\n";
}

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string Csv(const Json& rows) {
  const std::vector<std::string> keys =
      rows.empty() ? std::vector<std::string>() : GroupKeys(rows[0]);
  std::vector<std::string> header = keys;
  for (const char* name :
       {"n", "n_failed", "n_diverged", "n_clusters", "success", "success_ci95_lo",
        "success_ci95_hi", "pia", "intent", "penetration_max_mm", "physics_success",
        "intent_ci95_lo", "intent_ci95_hi", "pia_human", "pia_human_ci95_lo",
        "pia_human_ci95_hi"}) {
    header.push_back(name);
  }
  std::string out = fmt::format("{}\n", fmt::join(header, ","));
  auto number = [](const Json& v) { return v.is_null() ? std::string() : v.dump(); };
  for (const Json& row : rows) {
    std::vector<std::string> fields;
    for (const std::string& key : keys) fields.push_back(CsvField(Field(row, key)));
    auto bound = [&](const std::string& key, int i) {
      const Json ci = Value(row, key);
      return ci.is_array() && ci.size() == 2 ? ci[i] : Json(nullptr);
    };
    for (const Json& v : {Value(row, "n"), Value(row, "n_failed"), Value(row, "n_diverged"),
                          Value(row, "n_clusters"), Value(row, "success"), bound("success_ci95", 0),
                          bound("success_ci95", 1), Value(row, "pia"), Value(row, "intent"),
                          Value(row, "penetration_max_mm"), Value(row, "physics_success"),
                          bound("intent_ci95", 0), bound("intent_ci95", 1), Value(row, "pia_human"),
                          bound("pia_human_ci95", 0), bound("pia_human_ci95", 1)}) {
      fields.push_back(number(v));
    }
    out += fmt::format("{}\n", fmt::join(fields, ","));
  }
  return out;
}

}  // namespace

std::string EscapeMarkdown(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

std::string EscapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string EscapeLatex(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      default:
        out += c;
    }
  }
  return out;
}

TableFormat ParseTableFormat(std::string_view text) {
  if (text == "md") return TableFormat::kMarkdown;
  if (text == "tex") return TableFormat::kLatex;
  if (text == "csv") return TableFormat::kCsv;
  if (text == "json") return TableFormat::kJson;
  throw ResultsError("table format '" + std::string(text) + "' is not one of md, tex, csv, json");
}

std::string FormatTable(const nlohmann::ordered_json& summary, TableFormat format,
                        TableColumns columns) {
  if (!summary.contains("rows") || !summary["rows"].is_array()) {
    throw ResultsError("summary has no \"rows\" array");
  }
  const Json& rows = summary["rows"];
  switch (format) {
    case TableFormat::kMarkdown:
      return Markdown(Grid(rows, columns));
    case TableFormat::kLatex:
      return Latex(Grid(rows, columns));
    case TableFormat::kCsv:
      return Csv(rows);
    case TableFormat::kJson:
      return rows.dump(2) + "\n";
  }
  throw ResultsError("TableFormat " + std::to_string(static_cast<int>(format)) + " has no writer");
}

}  // namespace gd::results
