// Benchmark (not a test): evaluations per second of the Tune tab in headless Chromium,
// with a pool of 1 tuning worker and with a pool of 4 (the largest; the pool's size is
// min(navigator.hardwareConcurrency − 1, 4), so the script sets hardwareConcurrency to
// 2 and to 5 before the page loads). Each measurement opens a fresh page, runs a warm-up
// tune (the workers load and the JIT tiers up), then times a tune of XY_BUDGET (default
// 60) evaluations of the default scenario (the paper's circle, 10 s, DFCMACSMC) with c₁
// and η free, from the click on Start to the result shown, and counts the main thread's
// long tasks (over 50 ms) meanwhile. XY_DURATION=s shortens the scenario.
//
//   bash scripts/build-page.sh && node bench/bench-tune.mjs
import path from 'node:path';
import os from 'node:os';
import { serveDist } from '../tests/e2e/serve.mjs';
import { launch } from '../tests/e2e/browser.mjs';
import { openTuneTab } from './open.mjs';

const BUDGET = Number(process.env.XY_BUDGET ?? 60);
const DURATION = process.env.XY_DURATION;
const dir = process.argv[2] ?? 'dist';

const srv = await serveDist(path.resolve(dir));
const ctx = await launch();

async function open(cores) {
  const page = await openTuneTab(ctx, srv.base, cores, DURATION);
  const free = await page.$$eval('[data-testid^=tune-free-]', (els) => els.map((e) => e.dataset.testid));
  for (const id of free) {
    if (!/cmac\.(c1|eta)$/.test(id)) await page.uncheck(`[data-testid="${id}"]`);
  }
  return page;
}

/** Run a tune of `budget` evaluations; its wall time (ms) and the long tasks meanwhile. */
async function tune(page, budget) {
  await page.fill('[data-testid=tune-budget]', String(budget));
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.evaluate(() => {
    window.__longTasks = [];
    window.__tuneObserver?.disconnect();
    window.__tuneObserver = new PerformanceObserver((l) => window.__longTasks.push(...l.getEntries().map((e) => e.duration)));
    window.__tuneObserver.observe({ type: 'longtask' });
    window.__t0 = performance.now();
    document.querySelector('[data-testid=tune-start]').click();
  });
  await page.waitForFunction(() => {
    const s = document.querySelector('[data-testid=tune-status]').dataset.state;
    if (s === 'running') return false;
    window.__t1 = performance.now();
    return true;
  }, null, { timeout: 600000, polling: 'raf' });
  const state = await page.getAttribute('[data-testid=tune-status]', 'data-state');
  if (state !== 'done') throw new Error(`the tune ended ${state}: ${await page.textContent('[data-testid=tune-status]')}`);
  return page.evaluate(() => ({
    ms: window.__t1 - window.__t0,
    long: window.__longTasks.splice(0),
    place: document.querySelector('[data-testid=tune-progress-text]').textContent.split(' · ').at(-1),
    after: document.querySelector('[data-testid=tune-after]').dataset.value,
  }));
}

const rows = [];
for (const [label, cores] of [['1 worker', 2], ['pool of 4', 5]]) {
  const page = await open(cores);
  await tune(page, 8); // warm-up
  const r = await tune(page, BUDGET);
  rows.push({ label, ...r });
  await page.close();
}
const ua = await (async () => {
  const p = await ctx.newPage();
  const s = await p.evaluate(() => navigator.userAgent.match(/Chrome\/[\d.]+/)?.[0]);
  await p.close();
  return s;
})();
await ctx.close();
srv.server.close();

console.log(`tune benchmark: ${BUDGET} evaluations, default scenario${DURATION ? ` cut to ${DURATION} s` : ' (10 s)'}, c₁ and η free, circle, nominal plant; ${ua}; ${os.cpus().length} CPUs, load ${os.loadavg()[0].toFixed(1)}`);
for (const r of rows) {
  const long = r.long.length ? `, longest ${Math.max(...r.long).toFixed(0)} ms` : '';
  console.log(`  ${r.label.padEnd(10)} ${(BUDGET / (r.ms / 1000)).toFixed(1).padStart(6)} evaluations/s (${(r.ms / 1000).toFixed(2)} s; ${r.place}; main-thread tasks over 50 ms: ${r.long.length}${long}; best ${r.after})`);
}
if (rows[0].after !== rows[1].after) {
  console.error(`the result depends on the pool's size: ${rows[0].after} vs ${rows[1].after}`);
  process.exit(1);
}
console.log('  the same best objective with either pool (results do not depend on the number of workers)');
