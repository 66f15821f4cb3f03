// node page_check.cjs URL SCREENSHOT.png OUT.json TIMEOUT_S: opens the bridge's page in headless
// Chromium (/usr/bin/chromium, driven by playwright-core), waits until every chart holds data,
// lets it follow the run for 3 s more, saves a screenshot and writes OUT.json: the page's message
// counts, points per chart, the latencies from a state's publication to its drawing on the pitch
// chart (median, p99, n) and any error the page raised. Exit 0 when the charts filled, 3 when
// they did not within TIMEOUT_S, 1 on an error.
"use strict";
const { chromium } = require("playwright-core");
const fs = require("fs");

async function main() {
  const [url, shot, outPath, timeoutS] = process.argv.slice(2);
  const browser = await chromium.launch({
    executablePath: process.env.GG_CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           // A headless page is never in the foreground: without these, Chromium lowers its
           // renderer's priority and throttles its timers and frames like a hidden tab's.
           "--disable-renderer-backgrounding", "--disable-background-timer-throttling",
           "--disable-backgrounding-occluded-windows"],
  });
  const errors = [];
  const page = await browser.newPage({ viewport: { width: 1200, height: 1300 } });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  await page.goto(url);
  let filled = true;
  try {
    await page.waitForFunction(() => {
      const p = window.ggView && window.ggView.points;
      return p && p.pitch > 100 && p.plunge > 100 && p.flap > 30 && p.plan > 30 && p.wbar > 30;
    }, null, { timeout: Number(timeoutS) * 1000, polling: 100 });
  } catch (e) {
    filled = false;
  }
  if (filled) await page.waitForTimeout(3000);
  await page.screenshot({ path: shot, fullPage: true });
  const v = await page.evaluate(() => ({
    counts: window.ggView.counts, points: window.ggView.points,
    latencies: window.ggView.latencies_ms, arrival: window.ggView.arrival_ms,
    draw: window.ggView.draw_ms, connected: window.ggView.connected,
    status_rows: document.querySelectorAll("#status tbody tr").length,
  }));
  await browser.close();
  const stats = (a) => {
    const q = a.slice().sort((x, y) => x - y);
    const at = (f) => (q.length ? q[Math.min(q.length - 1, Math.floor(f * q.length))] : null);
    return { n: q.length, median: at(0.5), p99: at(0.99), max: q.length ? q[q.length - 1] : null };
  };
  const out = {
    filled, errors, counts: v.counts, points: v.points, connected: v.connected,
    status_rows: v.status_rows,
    // publication to drawing on the pitch chart; publication to the page's handler; one redraw
    latency_ms: stats(v.latencies), arrival_ms: stats(v.arrival), draw_ms: stats(v.draw),
  };
  fs.writeFileSync(outPath, JSON.stringify(out, null, 1));
  console.log(`page_check: ${JSON.stringify(out)}`);
  process.exit(filled ? 0 : 3);
}
main().catch((e) => { console.error(`page_check: ${e.stack || e}`); process.exit(1); });
