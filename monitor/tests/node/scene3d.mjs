// The dashboard's 3D view in a real browser (Debian's chromium, WebGL through SwiftShader, driven
// by playwright-core): the canvas draws the bodies (pixels that are not the background), and the
// picture changes between two moments of a push, live (a push from the page during a real-time
// loop) or in replay (exo_monitor --replay: the slider at two times, then play); mcap: the replay
// of the MCAP recording of the live run (exo_monitor --replay FILE.mcap): the push and the
// balance-loss ellipse are in it, and the picture changes from before the push to 1 s after it
// (MCAP_NAME: the file's name, when not live.mcap).
// Usage: node scene3d.mjs live|replay|mcap URL SCREENSHOT.png   (exit 1 on failure)
import { chromium } from "playwright-core";

const [mode, url, screenshot] = process.argv.slice(2);
const t0 = Date.now();
const stage = (what) => console.log(`  ${((Date.now() - t0) / 1000).toFixed(1)} s: ${what}`);
const fail = (why) => { console.error(`FAIL (${mode}): ${why}`); process.exitCode = 1; };
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  // WebGL on the CPU: SwiftShader (no GPU on these machines); the page's 2D canvases and the
  // compositing stay on Skia's CPU raster, as with --disable-gpu (through SwiftShader, the plots
  // held the page's thread 2-7 s a second)
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
         "--disable-accelerated-2d-canvas", "--disable-gpu-rasterization", "--disable-gpu-compositing",
         "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update"],
});
// the 3D canvas read back: pixels that differ from the background, kept for the next diff
const snap = (page) => page.evaluate(() => {
  const v = window.exohil.view3d;
  v.renderNow();
  const c = v.canvas, g = document.createElement("canvas");
  g.width = c.width; g.height = c.height;
  const x = g.getContext("2d");
  x.drawImage(c, 0, 0);
  const d = x.getImageData(0, 0, g.width, g.height).data;
  let drawn = 0;
  const grey = new Uint8Array(d.length / 4);
  for (let i = 0, k = 0; i < d.length; i += 4, ++k) {
    if (Math.abs(d[i] - 0xf4) + Math.abs(d[i + 1] - 0xf6) + Math.abs(d[i + 2] - 0xf8) > 30) ++drawn;
    grey[k] = (d[i] + d[i + 1] + d[i + 2]) / 3;
  }
  (window.snaps ??= []).push(grey);
  return { drawn, pixels: grey.length };
});
// the replay's slider set to time t, then the canvas read back
const sliderAt = async (page, t) => {
  await page.evaluate((t) => {
    const s = document.getElementById("replay-time");
    s.value = String(t);
    s.dispatchEvent(new Event("input"));
  }, t);
  return snap(page);
};
const changed = (page) => page.evaluate(() => {
  const [a, b] = window.snaps.slice(-2);
  let n = 0;
  for (let i = 0; i < a.length; ++i) if (Math.abs(a[i] - b[i]) > 40) ++n;
  return n;
});
const errors = [];
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1400 } });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto(url);
  stage("page loaded");
  await page.waitForFunction(() => window.exohil.view3d || document.getElementById("scene3d-note").textContent,
    null, { timeout: 30000 });
  const note = await page.textContent("#scene3d-note");
  if (!(await page.evaluate(() => !!window.exohil.view3d))) throw new Error(`no 3D view: ${note}`);
  await page.locator("#p-3d").scrollIntoViewIfNeeded();
  stage("3D view made");
  if (mode === "live") {
    await page.waitForFunction(() => window.exohil.byName.get("sim/poses").total > 100, null, { timeout: 30000 });
    stage("poses arriving");
    await page.waitForTimeout(500);
    const a = await snap(page);
    console.log(`live: ${a.drawn} of ${a.pixels} pixels drawn before the push`);
    if (a.drawn < 2000) fail(`the 3D view draws ${a.drawn} pixels`);
    await page.fill("#push-force", "260");
    await page.fill("#push-dir", "0");
    await page.fill("#push-dur", "0.15");
    await page.click("#push-button");
    stage("push sent");
    await page.waitForFunction(() => window.exohil.lastPushId > 0, null, { timeout: 20000 })
      .catch(async () => { throw new Error(`no push answer; the page says "${await page.textContent("#push-result")}"`); });
    await page.waitForTimeout(1200);  // the step it causes
    const b = await snap(page);
    const n = await changed(page);
    console.log(`live: ${n} pixels changed 1.2 s after the push (${b.drawn} drawn)`);
    if (n < 500) fail(`the 3D view hardly changed after a push: ${n} pixels`);
  } else if (mode === "mcap") {
    await page.waitForFunction(() => window.exohil.replay.run !== null || document.getElementById("scene3d-note").textContent,
      null, { timeout: 60000 });
    const run = await page.evaluate(() => {
      const r = window.exohil.replay.run;
      if (!r) return null;
      const h = r.truth.head, fx = h.get("push_force_x_n"), t = h.get("time_s");
      const pushed = r.truth.rows.find((row) => Math.abs(row[fx]) > 1);
      return { poses: r.poses.rows.length, truth: r.truth.rows.length, ellipse: !!r.ctl?.head.has("balance_threshold"),
               push: pushed ? pushed[t] : null, end: r.poses.rows.at(-1)[0], heights: r.summary.pushes.map((p) => p.height_m) };
    });
    if (!run) throw new Error(`no replay: the page says "${await page.textContent("#scene3d-note")}"`);
    const name = await page.textContent("#replay-name");
    console.log(`mcap: "${name}": ${run.poses} poses, ${run.truth} truth samples, ${run.end.toFixed(2)} s, push at ${run.push} s, heights ${run.heights}`);
    const file = process.env.MCAP_NAME ?? "live.mcap";
    if (!name.startsWith(`replay: ${file}`)) fail(`the replay is named "${name}"`);
    if (process.env.MCAP_NAME) {
      // a file cut short: what it holds up to its last whole chunk draws
      const a = await sliderAt(page, 0.5);
      console.log(`mcap: ${a.drawn} pixels drawn at 0.5 s`);
      if (a.drawn < 2000) fail(`the 3D view draws ${a.drawn} pixels`);
    } else {
      if (run.push === null || !run.ellipse || run.heights.length !== 1) fail("the recording's push, ellipse or push height is missing");
      const a = await sliderAt(page, run.push - 0.3);
      if (a.drawn < 2000) fail(`the 3D view draws ${a.drawn} pixels`);
      const b = await sliderAt(page, Math.min(run.end, run.push + 1.0));
      const n = await changed(page);
      console.log(`mcap: ${n} pixels changed from 0.3 s before the push to 1 s after it (${a.drawn}, ${b.drawn} drawn)`);
      if (n < 500) fail(`the replay hardly changed over the push: ${n} pixels`);
    }
  } else {
    await page.waitForFunction(() => window.exohil.replay.run !== null, null, { timeout: 30000 });
    const name = await page.textContent("#replay-name");
    if (!name.startsWith("replay: run (")) fail(`the replay is named "${name}"`);
    const a = await sliderAt(page, 1.0);
    console.log(`replay: ${a.drawn} of ${a.pixels} pixels drawn at 1.0 s`);
    if (a.drawn < 2000) fail(`the 3D view draws ${a.drawn} pixels`);
    const b = await sliderAt(page, 3.6);
    const n = await changed(page);
    console.log(`replay: ${n} pixels changed between 1.0 s and 3.6 s (${b.drawn} drawn)`);
    if (n < 500) fail(`the replay hardly changed between two moments of the push: ${n} pixels`);
    const clock = await page.textContent("#replay-clock");
    if (!clock.startsWith("3.60 /")) fail(`the clock reads "${clock}" at 3.6 s`);
    // play at 2x: the time moves on
    await page.selectOption("#replay-speed", "2");
    await page.click("#replay-play");
    await page.waitForTimeout(500);
    const t = await page.evaluate(() => window.exohil.replay.t);
    console.log(`replay: playing at 2x, ${t.toFixed(2)} s after 0.5 s from 3.6 s`);
    if (!(t > 3.9)) fail(`play at 2x: the time is ${t} after 0.5 s`);
    await page.click("#replay-play");  // pause, and back to the step for the screenshot
    await sliderAt(page, 3.6);
  }
  await page.locator("#p-3d").screenshot({ path: screenshot });
  console.log(`screenshot ${screenshot}`);
  if (errors.length > 0) fail(`errors in the page: ${errors.join("; ")}`);
} catch (e) {
  fail(`${e}${errors.length > 0 ? `; errors in the page: ${errors.join("; ")}` : ""}`);
} finally {
  await browser.close();
}
