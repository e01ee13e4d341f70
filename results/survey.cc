#include "results/survey.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "results/csv.h"
#include "results/error.h"
#include "results/run_dir.h"
#include "results/run_store.h"

namespace gd::results {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// Draws that are the same on every platform: std::mt19937_64's sequence is
// fixed by the standard, its distributions are not.
class Draws {
 public:
  explicit Draws(uint64_t seed) : engine_(seed) {}
  size_t Index(size_t n) {
    return static_cast<size_t>(static_cast<double>(engine_() >> 11) * 0x1.0p-53 *
                               static_cast<double>(n));
  }
  template <typename T>
  void Shuffle(std::vector<T>& v) {  // Fisher–Yates
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[Index(i)]);
  }
  std::string HexId() { return fmt::format("{:08x}", engine_() >> 32); }

 private:
  std::mt19937_64 engine_;
};

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ResultsError(fmt::format("{}: cannot be read", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// "002_hammer" -> "hammer", "mug_03" -> "mug 03": '_' and '-' read as spaces,
// and a leading catalogue number (TaskGrasp's object codes) dropped.
std::string Humanize(std::string text) {
  std::replace(text.begin(), text.end(), '_', ' ');
  std::replace(text.begin(), text.end(), '-', ' ');
  const size_t space = text.find(' ');
  if (space != std::string::npos && space > 0 &&
      std::all_of(text.begin(), text.begin() + static_cast<long>(space),
                  [](unsigned char c) { return std::isdigit(c); })) {
    text.erase(0, space + 1);
  }
  return text;
}

// The page: the plan's data as one JSON object in a script, the rest static.
constexpr const char* kPage = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>Grasp survey</title>
<style>
  body { font-family: system-ui, sans-serif; margin: 0; background: #f3f4f6; color: #111827; }
  header { position: sticky; top: 0; background: #1f2937; color: #f9fafb; padding: 12px 24px;
           display: flex; gap: 24px; align-items: center; flex-wrap: wrap; z-index: 1; }
  header h1 { font-size: 20px; margin: 0; }
  header select, header button { font-size: 15px; padding: 4px 10px; }
  #progress { font-variant-numeric: tabular-nums; }
  main { max-width: 1100px; margin: 0 auto; padding: 16px 24px 48px; }
  .intro { background: #fff; border-radius: 8px; padding: 12px 16px; margin-bottom: 16px; }
  .item { background: #fff; border-radius: 8px; padding: 16px; margin-bottom: 16px;
          border-left: 6px solid #d1d5db; }
  .item.done { border-left-color: #10b981; }
  .item h2 { font-size: 14px; margin: 0 0 6px; color: #6b7280; font-weight: normal; }
  .instruction { font-size: 18px; font-weight: 600; margin: 0 0 12px; }
  .views { display: flex; gap: 8px; flex-wrap: wrap; margin-bottom: 12px; }
  .views img { width: 320px; max-width: 100%; border: 1px solid #d1d5db; border-radius: 4px;
               background: #e5e7eb; }
  .noview { width: 320px; height: 240px; display: flex; align-items: center;
            justify-content: center; background: #e5e7eb; color: #6b7280; border-radius: 4px;
            border: 2px dashed #9ca3af; font-size: 16px; }
  .question { margin: 8px 0; }
  .question p { margin: 0 0 6px; }
  .scale { display: flex; gap: 6px; flex-wrap: wrap; }
  .scale label { display: flex; flex-direction: column; align-items: center; gap: 2px;
                 min-width: 110px; padding: 6px 4px; border: 1px solid #d1d5db;
                 border-radius: 6px; cursor: pointer; font-size: 13px; }
  .scale label:has(input:checked) { background: #dbeafe; border-color: #3b82f6; }
  .scale .num { font-weight: 700; font-size: 15px; }
  #empty { color: #6b7280; }
  #note { font-size: 13px; }
</style>
</head>
<body>
<header>
  <h1>Grasp survey</h1>
  <label>Rater <select id="rater"></select></label>
  <span id="progress"></span>
  <button id="download" type="button">Download answers (CSV)</button>
  <span id="note"></span>
</header>
<main>
  <div class="intro">
    Each item shows a robot hand grasping an object and the instruction it was given.
    Rate whether the grasp serves the instruction's intent, and say whether the hand holds
    the right part of the object. When done, press <b>Download answers (CSV)</b> and send
    the file back. Unanswered questions are left empty.
  </div>
  <div id="items"><p id="empty">Choose your rater id above.</p></div>
</main>
<script>
const DATA = /*DATA*/;
const LABELS = ["Strongly Disagree", "Disagree", "Neutral", "Agree", "Strongly Agree"];
const storeKey = "gdbench-survey-" + DATA.token;
let answers = {};
try { answers = JSON.parse(localStorage.getItem(storeKey) || "{}"); } catch (e) { answers = {}; }
const raterSelect = document.getElementById("rater");
const itemsBox = document.getElementById("items");

function save() { try { localStorage.setItem(storeKey, JSON.stringify(answers)); } catch (e) {} }
function el(tag, attrs, text) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}
function mine() { return answers[raterSelect.value] || (answers[raterSelect.value] = {}); }
function complete(a) { return a && a.intent !== undefined && a.part !== undefined; }

function progress() {
  const list = DATA.raters[raterSelect.value] || [];
  const done = list.filter(id => complete(mine()[id])).length;
  document.getElementById("progress").textContent =
      list.length ? done + " / " + list.length + " answered" : "";
  document.getElementById("download").disabled = !list.length;
  for (const card of itemsBox.querySelectorAll(".item")) {
    card.classList.toggle("done", complete(mine()[card.dataset.item]));
  }
}

function radio(name, value, checked, onPick) {
  const input = el("input", {type: "radio", name: name, value: String(value)});
  input.checked = checked;
  input.addEventListener("change", onPick);
  return input;
}

function render() {
  itemsBox.textContent = "";
  const list = DATA.raters[raterSelect.value];
  if (!list) { itemsBox.append(el("p", {id: "empty"}, "Choose your rater id above.")); progress(); return; }
  list.forEach((id, i) => {
    const item = DATA.items[id];
    const a = mine()[id] || {};
    const card = el("section", {class: "item", "data-item": id});
    card.append(el("h2", {}, "Item " + (i + 1) + " of " + list.length + " · " + id));
    card.append(el("p", {class: "instruction"}, "“" + item.instruction + "”"));
    const views = el("div", {class: "views"});
    if (item.views.length === 0) views.append(el("div", {class: "noview"}, "no render"));
    item.views.forEach((src, k) => views.append(el("img", {src: src, alt: "view " + (k + 1)})));
    card.append(views);

    const intent = el("div", {class: "question intent"});
    intent.append(el("p", {}, "The grasp fulfils the intent of the instruction."));
    const scale = el("div", {class: "scale"});
    LABELS.forEach((label, k) => {
      const box = el("label");
      box.append(radio("intent-" + id, k + 1, a.intent === k + 1, () => {
        (mine()[id] = mine()[id] || {}).intent = k + 1; save(); progress();
      }));
      box.append(el("span", {class: "num"}, String(k + 1)), el("span", {}, label));
      scale.append(box);
    });
    intent.append(scale);
    card.append(intent);

    const part = el("div", {class: "question part"});
    part.append(el("p", {}, "Is the grasp on the right part of the object?"));
    const yesno = el("div", {class: "scale"});
    for (const value of ["yes", "no"]) {
      const box = el("label");
      box.append(radio("part-" + id, value, a.part === value, () => {
        (mine()[id] = mine()[id] || {}).part = value; save(); progress();
      }));
      box.append(el("span", {class: "num"}, value === "yes" ? "Yes" : "No"));
      yesno.append(box);
    }
    part.append(yesno);
    card.append(part);
    itemsBox.append(card);
  });
  progress();
}

function csv() {
  const rater = raterSelect.value;
  const lines = ["rater,item,intent,part_correct"];
  for (const id of DATA.raters[rater]) {
    const a = mine()[id] || {};
    lines.push([rater, id, a.intent === undefined ? "" : a.intent, a.part || ""].join(","));
  }
  return lines.join("\n") + "\n";
}

document.getElementById("download").addEventListener("click", () => {
  const list = DATA.raters[raterSelect.value] || [];
  const open = list.filter(id => !complete(mine()[id])).length;
  document.getElementById("note").textContent = open ? open + " unanswered, left empty" : "";
  const url = URL.createObjectURL(new Blob([csv()], {type: "text/csv"}));
  const link = el("a", {href: url, download: "ratings-" + raterSelect.value + ".csv"});
  document.body.append(link);
  link.click();
  link.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10000);
});

const names = Object.keys(DATA.raters);
if (names.length > 1) raterSelect.append(el("option", {value: ""}, "choose…"));
for (const name of names) raterSelect.append(el("option", {value: name}, name));
raterSelect.addEventListener("change", render);
render();
</script>
</body>
</html>
)html";

std::string Joined(const std::vector<std::string>& names) {
  return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

std::string SurveyInstruction(const TrialRecord& trial) {
  if (!trial.details_json.empty()) {
    const Json details = Json::parse(trial.details_json, nullptr, /*allow_exceptions=*/false);
    if (details.is_object() && details.contains("instruction") &&
        details["instruction"].is_string() && !details["instruction"].get<std::string>().empty()) {
      return details["instruction"].get<std::string>();
    }
  }
  const std::string object = trial.object.empty() ? "object" : Humanize(trial.object);
  if (trial.task.empty()) return fmt::format("Grasp the {}.", object);
  return fmt::format("Grasp the {} to {}.", object, Humanize(trial.task));
}

SurveyPlan PlanSurvey(const std::vector<TrialRecord>& trials,
                      const std::map<std::string, std::vector<std::string>>& views,
                      const SurveyOptions& options) {
  if (options.raters < 1) {
    throw ResultsError(
        fmt::format("survey: --raters must be at least 1, found {}", options.raters));
  }
  std::vector<const TrialRecord*> finished;
  for (const TrialRecord& t : trials) {
    if (t.status != TrialStatus::kError) finished.push_back(&t);
  }
  std::sort(finished.begin(), finished.end(),
            [](const TrialRecord* a, const TrialRecord* b) { return a->trial_id < b->trial_id; });
  if (finished.empty()) {
    throw ResultsError("survey: the run has no finished (non-error) trials to rate");
  }
  const int n = static_cast<int>(finished.size());
  if (options.per_rater < 0 || options.per_rater > n) {
    throw ResultsError(fmt::format(
        "survey: --per-rater must be between 1 and the {} finished trials (0 for all), found {}", n,
        options.per_rater));
  }

  Draws draws(options.seed);
  SurveyPlan plan;
  std::set<std::string> used;
  for (const TrialRecord* t : finished) {
    SurveyItem item;
    do item.item = draws.HexId();
    while (!used.insert(item.item).second);
    item.trial_id = t->trial_id;
    item.instruction = SurveyInstruction(*t);
    if (auto it = views.find(t->trial_id); it != views.end()) {
      item.sources = it->second;
      std::sort(item.sources.begin(), item.sources.end());
      for (size_t k = 0; k < item.sources.size(); ++k) {
        item.images.push_back(fmt::format("images/{}-{}.png", item.item, k + 1));
      }
    }
    plan.items.push_back(std::move(item));
  }
  std::sort(plan.items.begin(), plan.items.end(),
            [](const SurveyItem& a, const SurveyItem& b) { return a.item < b.item; });

  std::vector<std::string> cycle;
  for (const SurveyItem& item : plan.items) cycle.push_back(item.item);
  draws.Shuffle(cycle);
  const int m = options.per_rater == 0 ? n : options.per_rater;
  for (int r = 0; r < options.raters; ++r) {
    const std::string rater = fmt::format("r{}", r + 1);
    plan.raters.push_back(rater);
    std::vector<std::string>& mine = plan.assignments[rater];
    for (int k = 0; k < m; ++k) mine.push_back(cycle[(static_cast<size_t>(r) * m + k) % n]);
    draws.Shuffle(mine);
  }
  return plan;
}

std::string SurveyPageHtml(const SurveyPlan& plan) {
  Json data = Json::object();
  data["token"] = plan.items.front().item + "-" + std::to_string(plan.items.size());
  data["raters"] = Json::object();
  for (const std::string& rater : plan.raters) data["raters"][rater] = plan.assignments.at(rater);
  data["items"] = Json::object();
  for (const SurveyItem& item : plan.items) {
    data["items"][item.item] = {{"instruction", item.instruction}, {"views", item.images}};
  }
  // "</" inside a script would end it early.
  std::string json = data.dump();
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 3)) {
    json.replace(at, 2, "<\\/");
  }
  std::string page = kPage;
  const std::string marker = "/*DATA*/";
  page.replace(page.find(marker), marker.size(), json);
  return page;
}

std::string SurveyTemplateCsv(const SurveyPlan& plan) {
  std::string out = "rater,item,intent,part_correct\n";
  for (const std::string& rater : plan.raters) {
    for (const std::string& item : plan.assignments.at(rater)) {
      out += fmt::format("{},{},,\n", rater, item);
    }
  }
  return out;
}

nlohmann::ordered_json SurveyKeyJson(const SurveyPlan& plan, const std::vector<TrialRecord>& trials,
                                     const SurveyOptions& options) {
  std::map<std::string, const TrialRecord*> by_id;
  for (const TrialRecord& t : trials) by_id[t.trial_id] = &t;
  Json key = Json::object();
  key["schema"] = 1;
  key["seed"] = options.seed;
  key["raters"] = Json::object();
  for (const std::string& rater : plan.raters) key["raters"][rater] = plan.assignments.at(rater);
  key["items"] = Json::object();
  for (const SurveyItem& item : plan.items) {
    const TrialRecord& t = *by_id.at(item.trial_id);
    key["items"][item.item] = {{"trial_id", t.trial_id}, {"benchmark", t.benchmark},
                               {"split", t.split},       {"hand", t.hand},
                               {"method", t.method},     {"variant", t.variant},
                               {"demos", t.demos},       {"object", t.object},
                               {"task", t.task},         {"instruction", item.instruction},
                               {"views", item.sources}};
  }
  return key;
}

SurveyPlan MakeSurvey(const fs::path& dir, const SurveyOptions& options, bool overwrite) {
  const std::vector<TrialRecord> trials = OpenRun(dir).LoadAll();
  const fs::path out = dir / kSurveyFolder;
  if (!overwrite && fs::exists(out / "key.json")) {
    throw ResultsError(
        fmt::format("{}: exists; ratings collected with it would not match a new key (use --force)",
                    (out / "key.json").string()));
  }
  std::map<std::string, std::vector<std::string>> views;
  for (const TrialRecord& t : trials) {
    const fs::path renders = dir / "renders" / t.trial_id;
    std::error_code ec;
    if (!fs::is_directory(renders, ec)) continue;
    for (const fs::directory_entry& entry : fs::directory_iterator(renders)) {
      if (entry.is_regular_file() && entry.path().extension() == ".png") {
        views[t.trial_id].push_back(fs::relative(entry.path(), dir).generic_string());
      }
    }
  }
  const SurveyPlan plan = PlanSurvey(trials, views, options);

  fs::remove_all(out / "images");
  fs::create_directories(out / "images");
  for (const SurveyItem& item : plan.items) {
    for (size_t k = 0; k < item.sources.size(); ++k) {
      fs::copy_file(dir / item.sources[k], out / item.images[k],
                    fs::copy_options::overwrite_existing);
    }
  }
  WriteAtomically(out / "index.html", SurveyPageHtml(plan));
  WriteAtomically(out / "template.csv", SurveyTemplateCsv(plan));
  WriteAtomically(out / "key.json", SurveyKeyJson(plan, trials, options).dump(2) + "\n");
  return plan;
}

SurveyKey ParseSurveyKey(const std::string& text, const std::string& path) {
  const Json key = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  auto bad = [&](const std::string& what) {
    return ResultsError(fmt::format("{}: not a survey key: {}", path, what));
  };
  if (!key.is_object() || !key.contains("schema") || !key["schema"].is_number() ||
      key["schema"] != 1)
    throw bad("expected {\"schema\": 1, ...}");
  if (!key.contains("items") || !key["items"].is_object()) throw bad("no \"items\" object");
  if (!key.contains("raters") || !key["raters"].is_object()) throw bad("no \"raters\" object");
  SurveyKey parsed;
  for (const auto& [item, entry] : key["items"].items()) {
    if (!entry.is_object() || !entry.contains("trial_id") || !entry["trial_id"].is_string()) {
      throw bad("items." + item + " has no \"trial_id\" string");
    }
    parsed.item_trials[item] = entry["trial_id"].get<std::string>();
  }
  for (const auto& [rater, items] : key["raters"].items()) {
    if (!items.is_array()) throw bad("raters." + rater + " is not an array of items");
    for (const Json& item : items) {
      if (!item.is_string() || !parsed.item_trials.count(item.get<std::string>())) {
        throw bad("raters." + rater + " names an item that is not in \"items\": " + item.dump());
      }
      parsed.assignments[rater].push_back(item.get<std::string>());
    }
  }
  return parsed;
}

ParsedRatings ParseRatingsCsv(const std::string& text, const std::string& file,
                              const SurveyKey& key) {
  ParsedRatings out;
  std::vector<std::string> lines;
  // Spreadsheets save CSV with a UTF-8 byte-order mark; it is not part of the header.
  std::istringstream in(text.rfind("\xEF\xBB\xBF", 0) == 0 ? text.substr(3) : text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (lines.empty()) {
    out.errors.push_back(fmt::format(
        "{}:1: expected a header line rater,item,intent,part_correct, found an empty file", file));
    return out;
  }
  const std::vector<std::string> header = SplitCsvLine(lines[0]);
  std::map<std::string, size_t> column;
  std::vector<std::string> missing;
  for (const char* name : {"rater", "item", "intent", "part_correct"}) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      missing.push_back(name);
    } else {
      column[name] = static_cast<size_t>(it - header.begin());
    }
  }
  if (!missing.empty()) {
    out.errors.push_back(fmt::format(
        "{}:1: expected the columns rater, item, intent, part_correct; missing {} (found: {})",
        file, Joined(missing), lines[0]));
    return out;
  }
  std::vector<std::string> raters;
  for (const auto& [rater, items] : key.assignments) raters.push_back(rater);

  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string where = fmt::format("{}:{}", file, i + 1);
    if (lines[i].find_first_not_of(" \t,") == std::string::npos) continue;  // blank line
    const std::vector<std::string> fields = SplitCsvLine(lines[i]);
    if (fields.size() != header.size()) {
      out.errors.push_back(fmt::format("{}: expected {} fields as in the header, found {}", where,
                                       header.size(), fields.size()));
      continue;
    }
    Rating r;
    r.rater = fields[column["rater"]];
    r.item = fields[column["item"]];
    r.source = where;
    const std::string intent = fields[column["intent"]];
    std::string part = fields[column["part_correct"]];
    std::transform(part.begin(), part.end(), part.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const size_t errors = out.errors.size();
    const auto assigned = key.assignments.find(r.rater);
    const auto item = key.item_trials.find(r.item);
    if (assigned == key.assignments.end()) {
      out.errors.push_back(fmt::format("{}: rater: expected one of {} (key.json), found '{}'",
                                       where, Joined(raters), r.rater));
    }
    if (item == key.item_trials.end()) {
      out.errors.push_back(
          fmt::format("{}: item: '{}' is not an item of this survey (key.json)", where, r.item));
    } else if (assigned != key.assignments.end() &&
               std::find(assigned->second.begin(), assigned->second.end(), r.item) ==
                   assigned->second.end()) {
      out.errors.push_back(
          fmt::format("{}: item '{}' was not given to rater {}", where, r.item, r.rater));
    }
    if (!intent.empty()) {
      if (intent.size() == 1 && intent[0] >= '1' && intent[0] <= '5') {
        r.intent = intent[0] - '0';
      } else {
        out.errors.push_back(fmt::format(
            "{}: intent: expected an integer 1-5 (or empty), found '{}'", where, intent));
      }
    }
    if (part == "yes" || part == "no") {
      r.part_correct = part == "yes";
    } else if (!part.empty()) {
      out.errors.push_back(
          fmt::format("{}: part_correct: expected yes or no (or empty), found '{}'", where,
                      fields[column["part_correct"]]));
    }
    if (out.errors.size() != errors) continue;
    if (!r.intent && !r.part_correct) continue;  // a template line left empty
    r.trial_id = item->second;
    out.ratings.push_back(std::move(r));
  }
  return out;
}

IngestReport IngestSurvey(const fs::path& dir, const std::vector<fs::path>& files) {
  RunStore store = OpenRun(dir);
  const fs::path key_path = dir / kSurveyFolder / "key.json";
  if (!fs::is_regular_file(key_path)) {
    throw ResultsError(
        fmt::format("{}: no survey key (run `gdbench survey make` first)", key_path.string()));
  }
  const SurveyKey key = ParseSurveyKey(ReadText(key_path), key_path.string());
  std::vector<std::string> errors;
  std::vector<Rating> ratings;
  std::map<std::pair<std::string, std::string>, std::string> seen;  // (rater, item) -> source
  for (const fs::path& file : files) {
    ParsedRatings parsed = ParseRatingsCsv(ReadText(file), file.string(), key);
    errors.insert(errors.end(), parsed.errors.begin(), parsed.errors.end());
    for (Rating& r : parsed.ratings) {
      const auto [it, inserted] = seen.try_emplace({r.rater, r.item}, r.source);
      if (!inserted) {
        errors.push_back(fmt::format("{}: rater {} × item {} again (first at {})", r.source,
                                     r.rater, r.item, it->second));
      } else {
        ratings.push_back(std::move(r));
      }
    }
  }
  if (!errors.empty()) {
    throw ResultsError(fmt::format("survey ingest: {} problem{}, nothing stored:\n{}",
                                   errors.size(), errors.size() == 1 ? "" : "s",
                                   fmt::join(errors, "\n")));
  }
  store.PutRatings(ratings);

  IngestReport report;
  report.ratings = static_cast<int>(ratings.size());
  report.files = static_cast<int>(files.size());
  const std::vector<Rating> stored = store.LoadRatings();
  report.intent_alpha = IntentAgreement(stored);
  report.part_alpha = PartAgreement(stored);
  report.summary = SummarizeRun(dir);
  WriteSummary(dir, report.summary);
  WriteTables(dir, report.summary);
  return report;
}

}  // namespace gd::results
