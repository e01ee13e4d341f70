// Opens the nightly dashboard (gdbench dashboard) in Debian's headless
// Chromium and checks what a reader sees: no script error or network
// request, every image (trend plots, renders of regressed trials) loaded,
// TRENDS trend plots and REGRESSIONS flagged regressions. Saves a screenshot.
//
//   node dashboard_test.mjs PAGE.html TRENDS REGRESSIONS SCREENSHOT.png
//
// Exit 0 when all holds, 1 with the reason on stderr otherwise.
import { chromium } from "playwright-core";
import { resolve } from "node:path";
import { pathToFileURL } from "node:url";

const [page_path, trends, regressions, screenshot] = process.argv.slice(2);
if (!screenshot) {
  console.error("usage: node dashboard_test.mjs PAGE.html TRENDS REGRESSIONS SCREENSHOT.png");
  process.exit(2);
}
const executablePath = process.env.GD_CHROMIUM || "/usr/bin/chromium";
const browser = await chromium.launch({ executablePath, headless: true });
try {
  const page = await (await browser.newContext({ viewport: { width: 1180, height: 900 } })).newPage();
  const problems = [];
  page.on("pageerror", (e) => problems.push("page error: " + e.message));
  page.on("requestfailed", (r) => problems.push("request failed: " + r.url()));
  page.on("request", (r) => {
    if (!r.url().startsWith("file:") && !r.url().startsWith("data:"))
      problems.push("network request: " + r.url());
  });
  await page.goto(pathToFileURL(resolve(page_path)).href);
  await page.waitForFunction(() => [...document.images].every((i) => i.complete));
  const broken = await page.$$eval("img", (imgs) =>
    imgs.filter((i) => i.naturalWidth === 0).map((i) => i.src));
  if (broken.length) throw new Error("images that did not load: " + broken.join(" "));
  const shown_trends = await page.$$eval(".trend img", (e) => e.length);
  const shown_regressions = await page.$$eval("#regressions .regression", (e) => e.length);
  const renders = await page.$$eval("#regressions .flipped img", (e) => e.length);
  const flagged_rows = await page.$$eval("#latest tr.regression", (e) => e.length);
  console.log(`trends ${shown_trends}, regressions ${shown_regressions}, renders ${renders}, flagged rows ${flagged_rows}`);
  if (shown_trends !== Number(trends)) throw new Error(`expected ${trends} trend plots`);
  if (shown_regressions !== Number(regressions) || flagged_rows !== Number(regressions))
    throw new Error(`expected ${regressions} regressions, flagged in the table too`);
  if (Number(regressions) > 0 && renders === 0) throw new Error("no render of a regressed trial");
  if (problems.length) throw new Error(problems.join("; "));
  await page.screenshot({ path: screenshot, fullPage: true });
} catch (e) {
  console.error(e.message);
  process.exitCode = 1;
} finally {
  await browser.close();
}
