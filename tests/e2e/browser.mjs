// Launch Debian's Chromium through playwright-core with the flags this closed network needs.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serveDist } from './serve.mjs';

export async function launch() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'xytune-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1400, height: 900 },
    args: [
      '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--disable-dev-shm-usage',
    ],
  });
  return context;
}

export const ARTIFACTS = path.resolve('tests/e2e/artifacts');

/** The native `xytune` binary the end-to-end tests compare the browser with. */
export function nativeXytune() {
  for (const p of ['target/release/xytune', 'target/debug/xytune']) {
    if (fs.existsSync(p)) return path.resolve(p);
  }
  throw new Error('no native xytune binary: build it with `cargo build -p xytune-rig` first');
}
fs.mkdirSync(ARTIFACTS, { recursive: true });

/** Count non-background pixels of a canvas (proves something was drawn). */
export async function inkedPixels(page, testid) {
  return page.evaluate((id) => {
    const c = document.querySelector(`[data-testid=${id}]`);
    if (!c) return -1;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, g, b, a] = [d[i], d[i + 1], d[i + 2], d[i + 3]];
      if (a > 0 && !(r > 240 && g > 240 && b > 240) && !(r < 30 && g < 30 && b < 40)) n++;
    }
    return n;
  }, testid);
}

/**
 * Type a 200 s run length (20× the default scenario's) into the Run tab without committing
 * it, and from now on record the time of every painted frame in `window.__frames`.
 */
export async function prepareHeavyEdit(page) {
  await page.click('[data-testid=tab-run]');
  await page.fill('[data-testid="field-duration"]', '200');
  await page.evaluate(() => {
    window.__frames = [];
    const tick = (t) => { window.__frames.push(t); requestAnimationFrame(tick); };
    requestAnimationFrame(tick);
  });
}

/** The WCAG 2.x A/AA rules and axe's best practices: what the dashboard is held to. */
const AXE_TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa', 'wcag22aa', 'best-practice'];
const AXE_SOURCE = path.resolve('node_modules/axe-core/axe.min.js');

/**
 * Run axe-core (Deque's accessibility engine, from node_modules) on the page as it is now:
 * its violations as `id: help (selectors of the first nodes)` strings, empty when it finds
 * none. The canvases' pixels are not judged (axe reads the DOM): their names and roles are.
 */
export async function axeViolations(page) {
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) {
    await page.addScriptTag({ content: fs.readFileSync(AXE_SOURCE, 'utf8') });
  }
  const violations = await page.evaluate(
    (tags) => window.axe.run(document, { runOnly: { type: 'tag', values: tags } }).then((r) => r.violations
      .map((v) => ({ id: v.id, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')) }))),
    AXE_TAGS,
  );
  return violations.map((v) => `${v.id}: ${v.help} (${v.nodes.slice(0, 3).join(', ')}${v.nodes.length > 3 ? ', …' : ''})`);
}

/** Wait until the live run has settled (no run in flight). */
export const settled = (page) =>
  page.waitForSelector('[data-testid=run-status][data-running=false]', { state: 'attached', timeout: 20000 });

/** The URL fragment once it has stopped changing (the URL write is debounced). */
export async function steadyFragment(page) {
  let hash = await page.evaluate(() => location.hash);
  for (;;) {
    await settled(page);
    await page.waitForTimeout(600);
    const now = await page.evaluate(() => location.hash);
    if (now === hash) return hash;
    hash = now;
  }
}

/** A new page of `ctx` that collects page errors and console errors into the array it returns. */
export async function pageWithErrors(ctx) {
  const page = await ctx.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  return { page, errors };
}

/** Open the dashboard at `base` with empty storage, once its first run is shown. */
export async function openFresh(page, base) {
  await page.goto(base + 'blank');
  await page.evaluate(() => localStorage.clear());
  await page.goto(base);
  await page.waitForFunction(
    () => /µm$/.test(document.querySelector('[data-testid=metric-ate]')?.textContent ?? ''),
    null, { timeout: 20000 },
  );
}

/**
 * The release build (dist/) served on localhost and a Chromium for one test file, started
 * in its `before` and closed in its `after`: `env.srv` and `env.ctx` once `before` has run.
 */
export function servedDist(before, after) {
  const env = {};
  before(async () => {
    env.srv = await serveDist(path.resolve('dist'));
    env.ctx = await launch();
  });
  after(async () => {
    await env.ctx?.close();
    env.srv?.server.close();
  });
  return env;
}
