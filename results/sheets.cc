#include "results/sheets.h"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <set>

#include "results/csv.h"
#include "results/error.h"

namespace gd::results {
namespace {

const std::vector<std::string> kGraspHeader = {"object", "method", "trial", "success", "notes"};
const std::vector<std::string> kManipulationHeader = {
    "task", "object", "method", "trial", "generation", "grasp", "manipulation", "notes"};

const std::vector<std::string>& HeaderOf(SheetKind kind) {
  return kind == SheetKind::kGrasp ? kGraspHeader : kManipulationHeader;
}

void CheckName(const std::string& name, const char* what) {
  if (name.empty() || name.find_first_of(",\"\r\n") != std::string::npos)
    throw ResultsError(fmt::format(
        "{} '{}': expected a non-empty name without commas, quotes or line breaks", what, name));
}

std::string Percent(int n, int d) { return d == 0 ? "–" : fmt::format("{:.1f}", 100.0 * n / d); }

std::string Escape(const std::string& text, TableFormat format) {
  return format == TableFormat::kLatex ? EscapeLatex(text) : EscapeMarkdown(text);
}

// A grid of strings as md or a booktabs tabular; `groups` (name, width)
// above the header when non-empty.
std::string Grid(const std::vector<std::pair<std::string, int>>& groups,
                 const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows, TableFormat format) {
  std::string out;
  if (format == TableFormat::kLatex) {
    out = "\\begin{tabular}{l" + std::string(header.size() - 1, 'c') + "}\n\\toprule\n";
    if (!groups.empty()) {
      std::string rules;
      int first = 2;
      for (const auto& [name, width] : groups) {
        out += fmt::format(" & \\multicolumn{{{}}}{{c}}{{{}}}", width, Escape(name, format));
        rules += fmt::format("\\cmidrule(lr){{{}-{}}}", first, first + width - 1);
        first += width;
      }
      out += " \\\\\n" + rules + "\n";
    }
    for (size_t i = 0; i < header.size(); ++i) out += (i ? " & " : "") + Escape(header[i], format);
    out += " \\\\\n\\midrule\n";
    for (const auto& row : rows) {
      for (size_t i = 0; i < row.size(); ++i) out += (i ? " & " : "") + Escape(row[i], format);
      out += " \\\\\n";
    }
    return out + "\\bottomrule\n\\end{tabular}\n";
  }
  std::vector<std::string> titles = header;
  if (!groups.empty()) {
    size_t column = 1;
    for (const auto& [name, width] : groups)
      for (int k = 0; k < width; ++k, ++column) titles[column] = header[column] + " (" + name + ")";
  }
  out = "|";
  for (const std::string& t : titles) out += " " + t + " |";
  out += "\n| :--- |";
  for (size_t i = 1; i < titles.size(); ++i) out += " ---: |";
  out += "\n";
  for (const auto& row : rows) {
    out += "|";
    for (const std::string& cell : row) out += " " + cell + " |";
    out += "\n";
  }
  return out;
}

}  // namespace

std::string MakeSheet(const SheetRequest& request) {
  if (request.methods.empty()) throw ResultsError("a sheet needs at least one method");
  if (request.items.empty())
    throw ResultsError(request.kind == SheetKind::kGrasp
                           ? "a sheet needs at least one object"
                           : "a sheet needs at least one task:object");
  if (request.trials < 1 || request.trials > 1000)
    throw ResultsError(fmt::format("trials: expected 1 to 1000, found {}", request.trials));
  for (const std::string& m : request.methods) CheckName(m, "method");
  std::string out = fmt::format("{}\n", fmt::join(HeaderOf(request.kind), ","));
  for (const std::string& item : request.items) {
    std::string prefix = item;
    if (request.kind == SheetKind::kManipulation) {
      const size_t colon = item.find(':');
      if (colon == std::string::npos)
        throw ResultsError(fmt::format("'{}': expected task:object", item));
      CheckName(item.substr(0, colon), "task");
      CheckName(item.substr(colon + 1), "object");
      prefix = item.substr(0, colon) + "," + item.substr(colon + 1);
    } else {
      CheckName(item, "object");
    }
    for (const std::string& method : request.methods)
      for (int t = 1; t <= request.trials; ++t)
        out += fmt::format("{},{},{},{}\n", prefix, method, t,
                           request.kind == SheetKind::kGrasp ? "," : ",,,");
  }
  return out;
}

Sheet ReadSheet(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ResultsError(fmt::format("{}: cannot be read", path.string()));
  const std::string file = path.string();
  std::string text;
  if (!std::getline(in, text))
    throw ResultsError(fmt::format("{}: empty: expected a header line", file));
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // spreadsheets' "CSV UTF-8"
  const std::vector<std::string> header = SplitCsvLine(text);
  Sheet sheet;
  if (header == kManipulationHeader) {
    sheet.kind = SheetKind::kManipulation;
  } else if (header != kGraspHeader) {
    throw ResultsError(fmt::format("{}: line 1: expected the header '{}' or '{}', found '{}'", file,
                                   fmt::join(kGraspHeader, ","),
                                   fmt::join(kManipulationHeader, ","), text));
  }
  const bool grasp = sheet.kind == SheetKind::kGrasp;
  const size_t first_outcome = grasp ? 3 : 4, stages = grasp ? 1 : 3;
  std::set<std::string> seen;
  for (int line = 2; std::getline(in, text); ++line) {
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    const std::vector<std::string> f = SplitCsvLine(text);
    auto fail = [&](size_t column, const std::string& expected) -> void {
      throw ResultsError(fmt::format("{}: line {}: column '{}': expected {}, found '{}'", file,
                                     line, header[column], expected,
                                     column < f.size() ? f[column] : ""));
    };
    if (f.size() != header.size()) {
      throw ResultsError(fmt::format("{}: line {}: expected {} fields ({}), found {}", file, line,
                                     header.size(), fmt::join(header, ","), f.size()));
    }
    SheetRow row;
    row.line = line;
    size_t c = 0;
    if (!grasp) row.task = f[c++];
    row.object = f[c++];
    row.method = f[c++];
    for (size_t k = 0; k < c; ++k)
      if (f[k].empty()) fail(k, "a name");
    const std::string& trial = f[c];
    if (trial.empty() || trial.size() > 4 ||
        trial.find_first_not_of("0123456789") != std::string::npos || std::stoi(trial) < 1)
      fail(c, "a trial number from 1");
    row.trial = std::stoi(trial);
    bool stopped = false;
    for (size_t s = 0; s < stages; ++s) {
      const size_t column = first_outcome + s;
      const std::string& v = f[column];
      if (stopped) {
        if (!v.empty()) fail(column, "empty: an earlier stage failed, so this one did not happen");
        row.outcomes.push_back(-1);
        continue;
      }
      if (v != "0" && v != "1")
        fail(column, s == 0 ? "1 (succeeded) or 0 (failed)"
                            : "1 or 0 (the stage before succeeded, so this one happened)");
      row.outcomes.push_back(v == "1");
      stopped = v == "0";
    }
    const std::string key = fmt::format("{}|{}|{}|{}", row.task, row.object, row.method, row.trial);
    if (!seen.insert(key).second) {
      throw ResultsError(fmt::format("{}: line {}: trial {} of {} on {}{} appears twice", file,
                                     line, row.trial, row.method, row.object,
                                     grasp ? "" : " (" + row.task + ")"));
    }
    sheet.rows.push_back(row);
  }
  if (sheet.rows.empty()) throw ResultsError(fmt::format("{}: no filled row", file));
  return sheet;
}

std::string FormatSheetTable(const Sheet& sheet, TableFormat format) {
  if (format != TableFormat::kMarkdown && format != TableFormat::kLatex)
    throw ResultsError("a sheet's table is written as md or tex");
  std::vector<std::string> methods, items;
  auto add = [](std::vector<std::string>& list, const std::string& v) {
    if (std::find(list.begin(), list.end(), v) == list.end()) list.push_back(v);
  };
  const bool grasp = sheet.kind == SheetKind::kGrasp;
  // (method, item) -> trials, and per stage the trials that got through it.
  std::map<std::pair<std::string, std::string>, std::pair<int, std::vector<int>>> counts;
  for (const SheetRow& r : sheet.rows) {
    const std::string item = grasp ? r.object : r.task + " (" + r.object + ")";
    add(methods, r.method);
    add(items, item);
    auto& [trials, passed] = counts[{r.method, item}];
    passed.resize(r.outcomes.size());
    ++trials;
    for (size_t s = 0; s < r.outcomes.size(); ++s) passed[s] += r.outcomes[s] == 1;
  }
  std::vector<std::vector<std::string>> rows;
  if (grasp) {
    std::vector<std::string> header = {"Method"};
    for (const std::string& item : items) header.push_back(item);
    header.push_back("Success (%)");
    for (const std::string& m : methods) {
      std::vector<std::string> row = {m};
      int held = 0, total = 0;
      for (const std::string& item : items) {
        const auto it = counts.find({m, item});
        if (it == counts.end()) {
          row.push_back("–");
          continue;
        }
        row.push_back(fmt::format("{}/{}", it->second.second[0], it->second.first));
        held += it->second.second[0];
        total += it->second.first;
      }
      row.push_back(Percent(held, total));
      rows.push_back(row);
    }
    return Grid({}, header, rows, format);
  }
  std::vector<std::pair<std::string, int>> groups;
  std::vector<std::string> header = {"Method"};
  for (const std::string& item : items) {
    groups.emplace_back(item, 3);
    for (const char* stage : {"Generation", "Grasp", "Manipulation"}) header.push_back(stage);
  }
  for (const std::string& m : methods) {
    std::vector<std::string> row = {m};
    for (const std::string& item : items) {
      const auto it = counts.find({m, item});
      for (int s = 0; s < 3; ++s)
        row.push_back(it == counts.end() ? "–" : Percent(it->second.second[s], it->second.first));
    }
    rows.push_back(row);
  }
  return Grid(groups, header, rows, format);
}

}  // namespace gd::results
