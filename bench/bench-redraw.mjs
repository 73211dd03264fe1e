// Benchmark (not a test): edit-to-redraw time of the release page in headless Chromium.
// A scripted sequence of edits (control-point drag steps, gain changes, slider moves,
// keyboard nudges). Each edit is timed from its input event's timeStamp to the end of the
// last canvas redraw it caused (window.__xytuneTimings) and to the end of the frame that
// shows it (window.__xytunePaintTimings), and to the metrics shown (the worker scores a run
// while the page draws it: window.__xytuneScoredTimings). Prints median and worst, the simulation and
// metrics times (in the simulation worker), the legs of the run's trip through the
// worker, and the main thread's long tasks (over 50 ms, from a PerformanceObserver).
// Then one heavy edit (a 200 s run, 20× the default) with the same figures: the page must
// keep painting while it runs. XY_SPLIT=1 also prints the medians per kind of edit;
// XY_POINT=k drags and nudges control point k instead of point 1 (whose knot span starts
// at u = 0, so no run of the default script can continue an earlier one: see
// xytune_core::rerun).
//
//   bash scripts/build-page.sh && node bench/bench-redraw.mjs
import { prepareHeavyEdit } from '../tests/e2e/browser.mjs';
import { openDashboard } from './open.mjs';

const DRAG_STEPS = 24;
const GAINS = [250, 200, 150, 120, 100, 80, 60, 90, 130, 170, 220, 300];
const KEYS = 8;
const POINT = Number(process.env.XY_POINT ?? 1);

const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  return {
    n: s.length,
    median: s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]),
    p90: q(0.9),
    worst: s[s.length - 1],
    best: s[0],
  };
};
const fmt = (x) => x.toFixed(1).padStart(6);

// Optional argument: another build directory (default dist/).
const { srv, ctx, page } = await openDashboard(process.argv[2] ?? 'dist');
await page.waitForTimeout(300);
// Long tasks (≥ 50 ms) of the main thread from here on.
await page.evaluate(() => {
  window.__longTasks = [];
  new PerformanceObserver((l) => window.__longTasks.push(...l.getEntries().map((e) => e.duration)))
    .observe({ type: 'longtask' });
});
const count = () => page.evaluate(() => window.__xytuneTimings.length);
// Builds before the frame timing have no __xytunePaintTimings (then it is not printed).
const hasPaint = await page.evaluate(() => Array.isArray(window.__xytunePaintTimings));
const painted = () => page.evaluate(() => window.__xytunePaintTimings.length);
// Builds before the metrics came in a message of their own have no __xytuneScoredTimings.
const hasScored = await page.evaluate(() => Array.isArray(window.__xytuneScoredTimings));
const scoredCount = () => page.evaluate(() => window.__xytuneScoredTimings.length);
/** Run `act`, then wait until it has recorded one more timing and its frame is painted. */
async function edit(act) {
  const n = await count();
  const p = hasPaint ? await painted() : 0;
  const sc = hasScored ? await scoredCount() : 0;
  await act();
  await page.waitForFunction((k) => window.__xytuneTimings.length > k, n, { timeout: 10000 });
  if (hasPaint) await page.waitForFunction((k) => window.__xytunePaintTimings.length > k, p, { timeout: 10000 });
  if (hasScored) await page.waitForFunction((k) => window.__xytuneScoredTimings.length > k, sc, { timeout: 10000 });
}

// Warm-up edit (first run of freshly compiled wasm tiers up the JIT); not counted.
await edit(async () => {
  await page.fill('[data-testid="field-gains.cmac.c1"]', '310');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
});
const warm = await count();

// 1. Drag control point POINT (default 1) in small steps.
await page.evaluate(() => window.scrollTo(0, 0));
const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
const [hx, hy] = (await page.getAttribute('[data-testid=contour-canvas]', 'data-handles'))
  .split(';')[POINT].split(',').map(Number);
await page.mouse.move(box.x + hx, box.y + hy);
await page.mouse.down();
for (let k = 1; k <= DRAG_STEPS; k++) {
  await edit(() => page.mouse.move(box.x + hx + 2 * k, box.y + hy - 1.5 * k));
}
await page.mouse.up();

// 2. Gain changes typed into fields.
for (const g of GAINS) {
  await edit(async () => {
    await page.fill('[data-testid="field-gains.cmac.c1"]', String(g));
    await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  });
}

// 3. Slider moves (reaching gain) and keyboard nudges of the selected point.
for (const pos of [300, 450, 600, 750]) {
  await edit(() => page.locator('[data-testid="slider-gains.cmac.eta"]').fill(String(pos)));
}
await page.locator('[data-testid=contour-canvas]').focus();
for (let k = 0; k < KEYS; k++) {
  await edit(() => page.keyboard.press(k % 2 ? 'ArrowUp' : 'ArrowRight'));
}

const all = await page.evaluate(() => [...window.__xytuneTimings]);
const timings = all.slice(warm);
const sim = await page.evaluate(() => [...window.__xytuneSimTimings]).then((x) => x.slice(-timings.length));
const metrics = await page.evaluate(() => [...window.__xytuneMetricsTimings]).then((x) => x.slice(-timings.length));
// Periods each run took unchanged from the run before (older builds have none).
const reused = await page.evaluate(() => [...(window.__xytuneReusedPeriods ?? [])]).then((x) => x.slice(-timings.length));
const paints = await page.evaluate(() => [...(window.__xytunePaintTimings ?? [])]).then((x) => x.slice(-timings.length));
const draws = await page.evaluate(() => [...(window.__xytuneDrawTimings ?? [])]).then((x) => x.slice(-timings.length));
const scored = await page.evaluate(() => [...(window.__xytuneScoredTimings ?? [])]).then((x) => x.slice(-timings.length));
// The legs of each run's trip through the worker (see runner::Trip).
const legs = {};
for (const [name, key] of [['post → worker', 'ToWorker'], ['in the worker', 'InWorker'], ['worker → page', 'FromWorker'], ['unpack', 'Unpack']]) {
  legs[name] = await page.evaluate((k) => [...(window[`__xytune${k}Timings`] ?? [])], key).then((x) => x.slice(-timings.length));
}
const runner = await page.evaluate(() => document.querySelector('[data-testid=run-status]')?.dataset.runner);
const long = await page.evaluate(() => window.__longTasks.splice(0));
const ua = await page.evaluate(() => `${navigator.userAgent.match(/Chrome\/[\d.]+/)?.[0]} dpr=${devicePixelRatio}`);

// 4. One heavy edit: a 200 s run. Frames painted while it runs, and its long tasks.
await prepareHeavyEdit(page);
await edit(() => page.press('[data-testid="field-duration"]', 'Enter'));
const heavy = await page.evaluate(() => {
  const t = window.__xytuneTimings.at(-1);
  const end = performance.now();
  const frames = window.__frames.filter((f) => f > end - t).length;
  return { t, frames, sim: window.__xytuneSimTimings.at(-1), long: window.__longTasks.splice(0) };
});
await ctx.close();
srv.server.close();

if (process.env.XY_SPLIT) {
  const med = (xs, a, b) => (xs.length >= b ? stats(xs.slice(a, b)).median.toFixed(1) : 'n/a');
  const kinds = [['drag steps', 0, DRAG_STEPS], ['gain edits', DRAG_STEPS, DRAG_STEPS + GAINS.length],
    ['slider moves', DRAG_STEPS + GAINS.length, DRAG_STEPS + GAINS.length + 4], ['key nudges', DRAG_STEPS + GAINS.length + 4, timings.length]];
  for (const [name, a, b] of kinds) {
    console.log(`  ${name}: edit → redraw ${med(timings, a, b)}, frame shown ${med(paints, a, b)}, sim ${med(sim, a, b)}, ` +
      `in the worker ${med(legs['in the worker'], a, b)}, redraw ${med(draws, a, b)} ms (medians)`);
  }
}
const t = stats(timings);
const s = stats(sim);
const m = stats(metrics);
const d = stats(draws);
console.log(`edit-to-redraw benchmark: ${t.n} edits (${DRAG_STEPS} drag steps of point ${POINT}, ${GAINS.length} gain edits, 4 slider moves, ${KEYS} key nudges), ${ua}`);
console.log('                     median    p90  worst   best   (ms)');
console.log(`  edit → redraw      ${fmt(t.median)} ${fmt(t.p90)} ${fmt(t.worst)} ${fmt(t.best)}`);
const pt = hasPaint ? stats(paints) : { median: NaN, p90: NaN, worst: NaN, best: NaN };
console.log(`  edit → frame shown ${fmt(pt.median)} ${fmt(pt.p90)} ${fmt(pt.worst)} ${fmt(pt.best)}   (the frame with the redraw produced: rAF, then a task)`);
if (scored.length) {
  const sc = stats(scored);
  console.log(`  edit → metrics     ${fmt(sc.median)} ${fmt(sc.p90)} ${fmt(sc.worst)} ${fmt(sc.best)}   (metrics panel updated; the worker scores while the page draws)`);
}
console.log(`  of which sim::run  ${fmt(s.median)} ${fmt(s.p90)} ${fmt(s.worst)} ${fmt(s.best)}`);
console.log(`  of which metrics   ${fmt(m.median)} ${fmt(m.p90)} ${fmt(m.worst)} ${fmt(m.best)}`);
for (const [name, xs] of Object.entries(legs)) {
  if (!xs.length) continue;
  const l = stats(xs);
  console.log(`    ${(name + ' ').padEnd(17)}${fmt(l.median)} ${fmt(l.p90)} ${fmt(l.worst)} ${fmt(l.best)}`);
}
if (d.n) console.log(`  of which redraw    ${fmt(d.median)} ${fmt(d.p90)} ${fmt(d.worst)} ${fmt(d.best)}   (main thread, run shown → last canvas drawn)`);
if (reused.length) {
  const resumed = reused.filter((r) => r > 0);
  console.log(`  runs continuing the run before: ${resumed.length} of ${reused.length}` +
    (resumed.length ? `, reusing a median ${stats(resumed).median} of 10000 periods` : ''));
}
console.log(`  runs computed in the ${runner === 'worker' ? 'simulation worker' : 'page (no worker)'}`);
console.log(`  main-thread tasks over 50 ms: ${long.length}${long.length ? `, longest ${Math.max(...long).toFixed(0)} ms` : ''}`);
console.log(`median edit-to-redraw ${t.median.toFixed(1)} ms, worst ${t.worst.toFixed(1)} ms; to the frame shown: median ${pt.median.toFixed(1)} ms, worst ${pt.worst.toFixed(1)} ms`);
const hl = heavy.long.length ? `, longest ${Math.max(...heavy.long).toFixed(0)} ms` : '';
console.log(`heavy edit (200 s run, 200000 periods): edit → redraw ${heavy.t.toFixed(0)} ms (sim::run ${heavy.sim.toFixed(0)} ms); ` +
  `${heavy.frames} frames painted meanwhile; main-thread tasks over 50 ms: ${heavy.long.length}${hl}`);
if (t.n < 30) {
  console.error(`only ${t.n} edits were timed (need ≥ 30)`);
  process.exit(1);
}
