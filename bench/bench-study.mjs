// Benchmark (not a test): robustness-study runs per second of the Tune tab in headless
// Chromium, with a pool of 1 tuning worker and with a pool of 4 (the pool's size is
// min(navigator.hardwareConcurrency − 1, 4), so the script sets hardwareConcurrency to 2
// and to 5 before the page loads). Each measurement opens a fresh page, runs a warm-up study
// (the workers load and the JIT tiers up), then times a study of XY_SAMPLES (default 50)
// plants × the four controllers of the default scenario (the circle, 10 s), mass and friction
// ±30 %, from the click on "Run study" to the last run in, and counts the main thread's long
// tasks (over 50 ms) meanwhile. XY_DURATION=s shortens the scenario.
//
//   bash scripts/build-page.sh && node bench/bench-study.mjs
import path from 'node:path';
import os from 'node:os';
import { serveDist } from '../tests/e2e/serve.mjs';
import { launch } from '../tests/e2e/browser.mjs';
import { openTuneTab } from './open.mjs';

const SAMPLES = Number(process.env.XY_SAMPLES ?? 50);
const DURATION = process.env.XY_DURATION;
const dir = process.argv[2] ?? 'dist';

const srv = await serveDist(path.resolve(dir));
const ctx = await launch();

const open = (cores) => openTuneTab(ctx, srv.base, cores, DURATION);

/** Run a study of `samples` plants; its wall time (ms), runs and the long tasks meanwhile. */
async function study(page, samples) {
  await page.fill('[data-testid=robust-samples]', String(samples));
  await page.press('[data-testid=robust-samples]', 'Tab');
  await page.evaluate(() => {
    window.__longTasks = [];
    window.__obs?.disconnect();
    window.__obs = new PerformanceObserver((l) => window.__longTasks.push(...l.getEntries().map((e) => e.duration)));
    window.__obs.observe({ type: 'longtask' });
    window.__t0 = performance.now();
    document.querySelector('[data-testid=robust-start]').click();
  });
  await page.waitForFunction(() => {
    if (document.querySelector('[data-testid=robust-status]').dataset.state === 'running') return false;
    window.__t1 = performance.now();
    return true;
  }, null, { timeout: 600000, polling: 'raf' });
  const state = await page.getAttribute('[data-testid=robust-status]', 'data-state');
  if (state !== 'done') throw new Error(`the study ended ${state}`);
  return page.evaluate(() => ({
    ms: window.__t1 - window.__t0,
    runs: Number(document.querySelector('[data-testid=robust-progress]').dataset.done),
    long: window.__longTasks.splice(0),
    p95: [...document.querySelectorAll('[data-testid^=robust-row-]')].map((r) => r.dataset.p95).join(','),
  }));
}

const rows = [];
for (const [label, cores] of [['1 worker', 2], ['pool of 4', 5]]) {
  const page = await open(cores);
  await study(page, 2); // warm-up
  rows.push({ label, ...(await study(page, SAMPLES)) });
  await page.close();
}
await ctx.close();
srv.server.close();

console.log(`study benchmark: ${SAMPLES} plants × 4 controllers, default scenario${DURATION ? ` cut to ${DURATION} s` : ' (10 s)'}, mass and friction ±30 %; ${os.cpus().length} CPUs, load ${os.loadavg()[0].toFixed(1)}`);
for (const r of rows) {
  const long = r.long.length ? `, longest ${Math.max(...r.long).toFixed(0)} ms` : '';
  console.log(`  ${r.label.padEnd(10)} ${(r.runs / (r.ms / 1000)).toFixed(1).padStart(6)} runs/s (${r.runs} runs in ${(r.ms / 1000).toFixed(2)} s; main-thread tasks over 50 ms: ${r.long.length}${long})`);
}
if (rows[0].p95 !== rows[1].p95) {
  console.error(`the result depends on the pool's size: ${rows[0].p95} vs ${rows[1].p95}`);
  process.exit(1);
}
console.log('  the same p95 ATE per controller with either pool');
