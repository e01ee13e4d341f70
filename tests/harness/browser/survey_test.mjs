// Drives the survey page (gdbench survey make) in Debian's headless Chromium:
// for each rater in ANSWERS.json ({rater: {item: {intent, part}}}) it picks
// the rater, checks that the page shows exactly those items, clicks the
// answers in, presses Download and saves the CSV as OUT/ratings-<rater>.csv.
// With a fourth argument, saves a screenshot of the first rater's page there.
//
//   node survey_test.mjs PAGE.html ANSWERS.json OUT [SCREENSHOT.png]
//
// Exit 0 when every step worked, 1 with the reason on stderr otherwise.
import { chromium } from "playwright-core";
import { readFileSync } from "node:fs";
import { join, resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [page_path, answers_path, out_dir, screenshot] = process.argv.slice(2);
if (!out_dir) {
  console.error("usage: node survey_test.mjs PAGE.html ANSWERS.json OUT [SCREENSHOT.png]");
  process.exit(2);
}
const answers = JSON.parse(readFileSync(answers_path, "utf8"));
const executablePath = process.env.GD_CHROMIUM || "/usr/bin/chromium";

const started = Date.now();
const browser = await chromium.launch({ executablePath, headless: true });
try {
  const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1180, height: 900 } });
  const page = await context.newPage();
  const problems = [];
  page.on("pageerror", (e) => problems.push("page error: " + e.message));
  page.on("requestfailed", (r) => problems.push("request failed: " + r.url()));
  page.on("request", (r) => {
    if (!r.url().startsWith("file:") && !r.url().startsWith("blob:") && !r.url().startsWith("data:"))
      problems.push("network request: " + r.url());
  });
  await page.goto(pathToFileURL(resolve(page_path)).href);

  let first = true;
  for (const [rater, items] of Object.entries(answers)) {
    await page.selectOption("#rater", rater);
    const shown = await page.$$eval(".item", (cards) => cards.map((c) => c.dataset.item));
    const wanted = Object.keys(items);
    if (shown.length !== wanted.length || !wanted.every((id) => shown.includes(id))) {
      throw new Error(`rater ${rater}: the page shows ${shown.join(" ")}, expected ${wanted.join(" ")}`);
    }
    for (const [id, a] of Object.entries(items)) {
      if (a.intent !== undefined) await page.check(`input[name="intent-${id}"][value="${a.intent}"]`);
      if (a.part !== undefined) await page.check(`input[name="part-${id}"][value="${a.part}"]`);
    }
    const progress = await page.textContent("#progress");
    console.log(`${rater}: ${progress}`);
    // Every image decoded (a broken relative path shows as naturalWidth 0).
    await page.waitForFunction(() => [...document.images].every((i) => i.complete));
    const broken = await page.$$eval("img", (imgs) =>
      imgs.filter((i) => !i.complete || i.naturalWidth === 0).map((i) => i.src));
    if (broken.length) throw new Error("images that did not load: " + broken.join(" "));
    if (first && screenshot) {
      // The top of the page (checking scrolled down to the last item).
      await page.evaluate(() => window.scrollTo(0, 0));
      await page.screenshot({ path: screenshot });
    }
    first = false;
    const [download] = await Promise.all([page.waitForEvent("download"), page.click("#download")]);
    if (download.suggestedFilename() !== `ratings-${rater}.csv`) {
      throw new Error(`download named ${download.suggestedFilename()}, expected ratings-${rater}.csv`);
    }
    await download.saveAs(join(out_dir, `ratings-${rater}.csv`));
  }
  if (problems.length) throw new Error(problems.join("; "));
  console.log(`browser: ${Object.keys(answers).length} raters in ${Date.now() - started} ms`);
} catch (e) {
  console.error("survey_test.mjs: " + e.message);
  process.exitCode = 1;
} finally {
  await browser.close();
}
