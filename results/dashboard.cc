#include "results/dashboard.h"

#include <fmt/format.h>

#include <map>
#include <set>
#include <tuple>

#include "results/cairo_file.h"
#include "results/error.h"
#include "results/paired.h"
#include "results/run_dir.h"
#include "results/summary.h"
#include "results/tables.h"

namespace gd::results {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
// benchmark, split, hand, method, variant, demos.
using GroupKey =
    std::tuple<std::string, std::string, std::string, std::string, std::string, std::string>;

GroupKey KeyOfRow(const Json& row) {
  auto text = [&](const char* key) { return row.value(key, std::string()); };
  return {text("benchmark"), text("split"),   text("hand"),
          text("method"),    text("variant"), text("demos")};
}

GroupKey KeyOf(const PairedComparison& c) {
  return {c.benchmark, c.split, c.hand, c.method, c.variant, c.demos};
}

std::string Label(const GroupKey& key) {
  const auto& [benchmark, split, hand, method, variant, demos] = key;
  return fmt::format("{}/{} · {} · {}{}{}", benchmark, split, hand, method,
                     variant.empty() || variant == "full" ? "" : ", " + variant,
                     demos.empty() ? "" : ", demos=" + demos);
}

std::string Percent(const Json& value) {
  return value.is_number() ? fmt::format("{:.1f}", 100 * value.get<double>()) : "–";
}

// One point of a group's trend.
struct TrendPoint {
  int night_index = 0;
  std::optional<double> success, low, high;
  bool regressed = false;
};

void DrawTrend(cairo_t* cr, double width, double height, const std::vector<TrendPoint>& points,
               int nights, const std::string& first_date, const std::string& last_date) {
  const double left = 40, right = width - 12, top = 12, bottom = height - 28;
  auto x_of = [&](int i) {
    return nights <= 1 ? (left + right) / 2 : left + (right - left) * i / (nights - 1.0);
  };
  auto y_of = [&](double v) { return bottom - (bottom - top) * v; };
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 10);
  cairo_set_line_width(cr, 1);
  for (int tick = 0; tick <= 4; ++tick) {
    const double y = y_of(tick / 4.0);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, y);
    cairo_line_to(cr, right, y);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
    cairo_move_to(cr, 4, y + 3);
    cairo_show_text(cr, fmt::format("{}%", 25 * tick).c_str());
  }
  cairo_move_to(cr, left, height - 8);
  cairo_show_text(cr, first_date.c_str());
  cairo_text_extents_t e;
  cairo_text_extents(cr, last_date.c_str(), &e);
  cairo_move_to(cr, right - e.width, height - 8);
  cairo_show_text(cr, last_date.c_str());
  // The line through the nights that have a rate, then each night's interval and point.
  cairo_set_source_rgb(cr, 0.0, 0.45, 0.70);
  cairo_set_line_width(cr, 1.5);
  bool started = false;
  for (const TrendPoint& p : points) {
    if (!p.success) continue;
    if (started)
      cairo_line_to(cr, x_of(p.night_index), y_of(*p.success));
    else
      cairo_move_to(cr, x_of(p.night_index), y_of(*p.success));
    started = true;
  }
  cairo_stroke(cr);
  for (const TrendPoint& p : points) {
    if (!p.success) continue;
    const double x = x_of(p.night_index);
    if (p.regressed)
      cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
    else
      cairo_set_source_rgb(cr, 0.0, 0.45, 0.70);
    if (p.low && p.high) {
      cairo_set_line_width(cr, 1);
      cairo_move_to(cr, x, y_of(*p.low));
      cairo_line_to(cr, x, y_of(*p.high));
      cairo_stroke(cr);
    }
    cairo_arc(cr, x, y_of(*p.success), p.regressed ? 4.5 : 3, 0, 2 * M_PI);
    cairo_fill(cr);
  }
}

}  // namespace

DashboardResult WriteDashboard(const RunHistory& history, const fs::path& out,
                               const DashboardOptions& options) {
  const std::vector<Night> nights = history.Nights();
  if (nights.empty())
    throw ResultsError(
        fmt::format("{}: holds no night yet (gdbench nightly adds them)", history.path().string()));
  fs::create_directories(out);

  // Each night's comparison with the night it was compared with, where both runs are still there.
  std::map<int64_t, int> index_of;
  for (size_t i = 0; i < nights.size(); ++i) index_of[nights[i].id] = static_cast<int>(i);
  std::map<int64_t, std::vector<TrialRecord>> trials;
  auto trials_of = [&](const Night& night) -> const std::vector<TrialRecord>* {
    if (!trials.count(night.id)) {
      if (!fs::is_directory(night.run_dir)) return nullptr;
      trials[night.id] = OpenRun(night.run_dir).LoadAll();
    }
    return &trials.at(night.id);
  };
  std::map<int64_t, std::vector<PairedComparison>> comparisons;
  for (const Night& night : nights) {
    if (!night.compared_with || !index_of.count(*night.compared_with)) continue;
    const Night& before = nights[index_of.at(*night.compared_with)];
    const auto* a = trials_of(before);
    const auto* b = trials_of(night);
    if (a && b) comparisons[night.id] = ComparePairedRuns(*a, *b);
  }
  auto regressed = [&](int64_t night, const GroupKey& key) {
    if (!comparisons.count(night)) return false;
    for (const PairedComparison& c : comparisons.at(night))
      if (KeyOf(c) == key && IsRegression(c, options.alpha)) return true;
    return false;
  };

  // Trends, one per group seen on any night.
  std::map<GroupKey, std::vector<TrendPoint>> trends;
  for (size_t i = 0; i < nights.size(); ++i) {
    for (const Json& row : nights[i].summary.value("rows", Json::array())) {
      TrendPoint p;
      p.night_index = static_cast<int>(i);
      if (row.contains("success") && row["success"].is_number())
        p.success = row["success"].get<double>();
      if (row.contains("success_ci95") && row["success_ci95"].is_array() &&
          row["success_ci95"].size() == 2 && row["success_ci95"][0].is_number()) {
        p.low = row["success_ci95"][0].get<double>();
        p.high = row["success_ci95"][1].get<double>();
      }
      p.regressed = regressed(nights[i].id, KeyOfRow(row));
      trends[KeyOfRow(row)].push_back(p);
    }
  }
  DashboardResult result;
  result.files.push_back(out / "index.html");
  const Night& latest = nights.back();
  std::string html = fmt::format(
      R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Nightly: {0}</title>
<style>
body {{ font-family: sans-serif; margin: 24px; color: #222; background: #fafafa; }}
h1 {{ font-size: 22px; }} h2 {{ font-size: 17px; margin-top: 28px; }}
.trends {{ display: flex; flex-wrap: wrap; gap: 12px; }}
.trend {{ background: #fff; border: 1px solid #ddd; padding: 8px; width: 372px; }}
.trend p {{ margin: 0 0 4px; font-size: 12px; }}
table {{ border-collapse: collapse; background: #fff; }}
td, th {{ border: 1px solid #ddd; padding: 4px 8px; font-size: 13px; text-align: right; }}
td:first-child, th:first-child {{ text-align: left; }}
tr.regression td {{ background: #fde8e8; }}
.flipped {{ display: inline-block; margin: 6px; font-size: 12px; vertical-align: top; }}
.flipped img {{ display: block; width: 240px; border: 1px solid #ccc; }}
</style></head><body>
<h1>Nightly: {0}</h1>
<p id="summary">{1} night(s); the latest, night {2}, {3}, git {4}, config {5}.</p>
<h2>Success over the nights (95 % cluster intervals; red: a significant drop)</h2>
<div class="trends">
)",
      EscapeHtml(latest.suite), nights.size(), latest.id, EscapeHtml(latest.recorded_at),
      EscapeHtml(latest.git), EscapeHtml(latest.config_hash));
  int k = 0;
  for (const auto& entry : trends) {
    // Named, not a structured binding: clang 14 does not capture those in lambdas.
    const GroupKey& key = entry.first;
    const std::vector<TrendPoint>& points = entry.second;
    const std::string name = fmt::format("trend_{}.svg", k++);
    WriteCairoFile(out / name, 360, 160, [&](cairo_t* cr) {
      DrawTrend(cr, 360, 160, points, static_cast<int>(nights.size()),
                nights.front().recorded_at.substr(0, 10), latest.recorded_at.substr(0, 10));
    });
    result.files.push_back(out / name);
    html += fmt::format(
        R"(<div class="trend"><p>{}</p><img src="{}" width="360" height="160" alt="success over the nights"></div>
)",
        EscapeHtml(Label(key)), name);
  }
  result.groups = static_cast<int>(trends.size());
  html += "</div>\n";

  // The latest night's table, against the night it was compared with.
  html += fmt::format("<h2>Night {} ({})</h2>\n", latest.id, EscapeHtml(latest.recorded_at));
  const auto compared = comparisons.find(latest.id);
  html += "<table id=\"latest\"><tr><th>Group</th><th>Success % [95 %] (n)</th>";
  if (compared != comparisons.end())
    html += fmt::format("<th>Night {} % (pairs)</th><th>Δ</th><th>p</th>", *latest.compared_with);
  html += "</tr>\n";
  for (const Json& row : latest.summary.value("rows", Json::array())) {
    const GroupKey key = KeyOfRow(row);
    const Json ci = row.value("success_ci95", Json());
    html += fmt::format("<tr{}><td>{}</td><td>{} [{}–{}] ({})</td>",
                        regressed(latest.id, key) ? " class=\"regression\"" : "",
                        EscapeHtml(Label(key)), Percent(row.value("success", Json())),
                        ci.is_array() && ci.size() == 2 ? Percent(ci[0]) : "–",
                        ci.is_array() && ci.size() == 2 ? Percent(ci[1]) : "–", row.value("n", 0));
    if (compared != comparisons.end()) {
      const PairedComparison* c = nullptr;
      for (const PairedComparison& x : compared->second)
        if (KeyOf(x) == key) c = &x;
      if (c && c->pairs > 0)
        html += fmt::format("<td>{:.1f} ({})</td><td>{:+.1f}</td><td>{:.3g}</td>",
                            100.0 * c->base_successes / c->pairs, c->pairs,
                            100.0 * (c->successes - c->base_successes) / c->pairs, c->p_value);
      else
        html += "<td>–</td><td>–</td><td>–</td>";
    }
    html += "</tr>\n";
  }
  html += "</table>\n";

  // The regressions: the trials that held the night before and fail now.
  html += "<h2>Regressions</h2>\n<div id=\"regressions\">\n";
  if (compared == comparisons.end()) {
    html += "<p>The latest night was not compared with an earlier one.</p>\n";
  } else {
    const Night& before = nights[index_of.at(*latest.compared_with)];
    std::map<std::string, const TrialRecord*> then;
    for (const TrialRecord& r : *trials_of(before)) then[r.trial_id] = &r;
    for (const PairedComparison& c : compared->second) {
      if (!IsRegression(c, options.alpha)) continue;
      ++result.latest_regressions;
      html += fmt::format(
          "<div class=\"regression\"><p><b>{}</b>: {:.1f} % → {:.1f} % over {} pairs ({} "
          "clusters), p = {:.3g}</p>\n",
          EscapeHtml(Label(KeyOf(c))), 100.0 * c.base_successes / c.pairs,
          100.0 * c.successes / c.pairs, c.pairs, c.clusters, c.p_value);
      for (const TrialRecord& r : *trials_of(latest)) {
        if (KeyOf(c) != GroupKey{r.benchmark, r.split, r.hand, r.method, r.variant, r.demos})
          continue;
        const auto old = then.find(r.trial_id);
        const auto success = [](const TrialRecord& t) {
          const auto it = t.metrics.find("success");
          return it != t.metrics.end() && it->second == 1;
        };
        if (old == then.end() || !success(*old->second) || success(r)) continue;
        const fs::path render = latest.run_dir / "renders" / r.trial_id / (options.camera + ".png");
        const std::string caption = EscapeHtml(fmt::format(
            "{} {}: {} → {} ({})", r.object, r.task, old->second->outcome, r.outcome, r.trial_id));
        if (fs::is_regular_file(render)) {
          const std::string link =
              EscapeHtml(fs::relative(render, fs::absolute(out)).generic_string());
          html += fmt::format(
              "<a class=\"flipped\" href=\"{0}\"><img src=\"{0}\" alt=\"{1}\">{1}</a>\n", link,
              caption);
        } else {
          html += fmt::format("<span class=\"flipped\">{} (no render)</span>\n", caption);
        }
      }
      html += "</div>\n";
    }
    if (result.latest_regressions == 0)
      html += "<p>None at p &lt; " + fmt::format("{}", options.alpha) + ".</p>\n";
  }
  html += "</div>\n</body></html>\n";
  WriteAtomically(out / "index.html", html);
  return result;
}

}  // namespace gd::results
