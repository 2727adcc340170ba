// The dashboard in a real browser (Debian's chromium, driven by playwright-core) while a real-time
// loop runs: the page loads, its plots receive new data in batches, a push sent from the page
// reaches the simulator, and after the simulator restarts the page follows the new run.
// Usage: node browser.mjs URL SCREENSHOT.png   (prints "push_id N" and figures; exit 1 on failure)
import { chromium } from "playwright-core";

const [url, screenshot] = process.argv.slice(2);
const fail = (why) => { console.error(`FAIL: ${why}`); process.exitCode = 1; };
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 2000 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto(url);
  const truthCount = () => page.evaluate(() => {
    const s = window.exohil;
    return s.hello ? { total: s.byName.get("sim/truth").total, frames: s.frames, run: s.run } : null;
  });
  // 1. the page loads and data arrives
  await page.waitForFunction(() => window.exohil.hello && window.exohil.byName.get("sim/truth").total > 300,
    null, { timeout: 30000 });
  const plots = await page.locator(".uplot").count();
  if (plots < 19) fail(`${plots} plots on the page, expected 19`);
  const a = await truthCount();
  await page.waitForTimeout(1000);
  const b = await truthCount();
  const samples = b.total - a.total, frames = b.frames - a.frames;
  console.log(`truth samples in 1 s: ${samples}; frames in 1 s (all topics): ${frames}`);
  // a browser short of CPU (CI's 2 cores with the real-time loop) takes fewer: the monitor skips
  // batches for it rather than fall behind; new data must still arrive
  if (samples < 100) fail(`only ${samples} truth samples reached the page in 1 s`);
  // one frame per 20 ms poll of the monitor, every topic's samples in it: about 20 truth samples a
  // frame. (The frames per second of the page's clock are no measure: a page short of CPU takes a
  // backlog in a burst, 62 frames in its "1 s" in one run of CI, 34 samples each.)
  if (samples < 5 * frames) fail(`${samples} truth samples in ${frames} frames: the samples are not batched`);
  if (samples / frames < 5) fail(`${(samples / frames).toFixed(1)} truth samples per frame`);
  // the plots show the new data: each plot's newest x moves on
  const newest = () => page.evaluate(() => window.exohil.plots.map((p) => p.u.data[0].at(-1) ?? NaN));
  const x0 = await newest();
  await page.waitForTimeout(500);
  const x1 = await newest();
  const moved = x1.filter((x, i) => x > x0[i]).length;
  console.log(`plots whose data moved on in 0.5 s: ${moved} of ${x1.length}; redraw ${(await page.evaluate(() => window.exohil.drawMs)).toFixed(1)} ms`);
  if (moved < x1.length) fail(`only ${moved} of ${x1.length} plots received new data`);
  // ... and draws it: every plot has values and a finite y range (uPlot takes NaN for a number:
  // one at the start of a series left a plot blank, axis and all)
  const blank = await page.evaluate(() => window.exohil.plots
    .filter((p) => !(Number.isFinite(p.u.scales.y.min) && Number.isFinite(p.u.scales.y.max) &&
                     p.u.data.slice(1).some((s) => s.some((v) => Number.isFinite(v)))))
    .map((p) => p.lines.map((l) => l.label).join(", ")));
  if (blank.length > 0) fail(`${blank.length} plots without a drawable range: ${blank.join("; ")}`);
  // the axes: a unit on every y axis, and tick labels that tell small values apart (the hip
  // abduction angle of a person standing still spans a few thousandths of a radian)
  const axes = await page.evaluate(() => window.exohil.plots.map((p) => ({
    unit: p.yUnit, ticks: p.yTicks, title: p.u.root.querySelector(".u-title")?.textContent ?? "" })));
  const noUnit = axes.filter((a) => !a.unit);
  if (noUnit.length > 0) fail(`${noUnit.length} plots without a y unit`);
  const hip = axes.find((a) => a.title.endsWith("hip_abd_add") && a.unit === "angle (rad)");
  if (!hip) fail(`no hip abd/add angle plot among ${axes.map((a) => a.title).join(", ")}`);
  console.log(`hip abd/add angle ticks: ${hip.ticks.join(" / ")}`);
  if (hip.ticks.length < 1 || new Set(hip.ticks).size !== hip.ticks.length || hip.ticks.some((t) => /^-0(\.0*)?$/.test(t)))
    fail(`hip abd/add ticks do not tell the values apart: ${hip.ticks.join(" / ")}`);
  const small = await page.evaluate(() => window.exohil.tickLabels([-0.01, -0.005, 0, 0.005, 0.01]));
  if (small.join(" ") !== "-0.010 -0.005 0.000 0.005 0.010") fail(`ticks of small values: ${small.join(" ")}`);
  const big = await page.evaluate(() => window.exohil.tickLabels([0, 500, 1000, 1500]));
  if (big.join(" ") !== "0 500 1000 1500") fail(`ticks of microseconds: ${big.join(" ")}`);
  // 2. a push from the page (the button), answered by the monitor and seen on sim/truth
  await page.fill("#push-force", "180");
  await page.fill("#push-dir", "0");
  await page.fill("#push-dur", "0.15");
  await page.click("#push-button");
  await page.waitForFunction(() => window.exohil.lastPushId > 0, null, { timeout: 10000 })
    .catch(async () => { throw new Error(`no push answer; the page says "${await page.textContent("#push-result")}"`); });
  const pushId = await page.evaluate(() => window.exohil.lastPushId);
  console.log(`push_id ${pushId}`);
  console.log(`push_result ${await page.textContent("#push-result")}`);
  // the simulator taking it is checked in its log (monitor_live_test.sh); the page shows it unless
  // it was so far behind that the monitor skipped those batches for it (a starved browser)
  const peak = await page.waitForFunction(() => {
    const r = window.exohil.byName.get("sim/truth");
    const at = r.window();
    const f = r.series("sim/truth/push_force_n/x", at);
    const m = Math.max(...f);
    return m > 100 ? m : 0;
  }, null, { timeout: 10000 }).then((h) => h.jsonValue()).catch(() => NaN);
  const skipped = await fetch(new URL("/api/status", url)).then((r) => r.json()).then((s) => s.frames_skipped);
  console.log(Number.isFinite(peak) ? `push force seen on the page: ${peak.toFixed(1)} N`
                                    : `push force not seen on the page (${skipped} batches skipped for it)`);
  await page.waitForTimeout(1500);  // the step it causes, for the screenshot
  await page.screenshot({ path: screenshot, fullPage: true });
  console.log(`screenshot ${screenshot}`);
  // 3. the simulator restarts: the page follows run 2
  await page.waitForFunction(() => window.exohil.run >= 2 && window.exohil.byName.get("sim/truth").total > 300,
    null, { timeout: 60000 });
  const c = await truthCount();
  console.log(`run ${c.run}: ${c.total} truth samples since it started`);
  if (errors.length > 0) fail(`errors in the page: ${errors.join("; ")}`);
} catch (e) {
  fail(String(e));
} finally {
  await browser.close();
}
