// A client that stays attached to exo_monitor for a while, for the benchmark: "dashboard" opens
// the page in Debian's chromium (playwright-core) and keeps it drawing; "foxglove" subscribes to
// every channel with @foxglove/ws-protocol. Prints what it received.
// Usage: node attach.mjs dashboard|foxglove URL SECONDS
import { chromium } from "playwright-core";
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const [mode, url, seconds] = process.argv.slice(2);
const ms = Number(seconds) * 1000;
if (mode === "dashboard") {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  const page = await browser.newPage({ viewport: { width: 1400, height: 2000 } });
  await page.goto(url);
  await page.waitForTimeout(ms);
  const got = await page.evaluate(() => ({ frames: window.exohil.frames, truth: window.exohil.byName.get("sim/truth")?.total ?? 0 }));
  console.log(`dashboard: ${got.frames} frames, ${got.truth} truth samples in the last run`);
  await browser.close();
} else {
  const { FoxgloveClient } = wsProtocol;
  const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  let messages = 0;
  client.on("advertise", (channels) => { for (const c of channels) client.subscribe(c.id); });
  client.on("message", () => { messages++; });
  await new Promise((r) => setTimeout(r, ms));
  console.log(`foxglove: ${messages} messages`);
  client.close();
}
process.exit(0);
