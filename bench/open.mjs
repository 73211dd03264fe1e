// Open the release page for a measurement script (bench-redraw.mjs, profile-edits.mjs).
import path from 'node:path';
import { serveDist } from '../tests/e2e/serve.mjs';
import { launch } from '../tests/e2e/browser.mjs';

/**
 * Serve the build directory `dir` (relative to the working directory), open the dashboard
 * on a fresh Chromium page with empty local storage, and wait for its first metrics.
 * Returns the server, the browser context and the page; close both when done.
 */
export async function openDashboard(dir) {
  const srv = await serveDist(path.resolve(dir));
  const ctx = await launch();
  const page = await ctx.newPage();
  await page.goto(srv.base + 'blank');
  await page.evaluate(() => localStorage.clear());
  await page.goto(srv.base);
  await page.waitForFunction(
    () => /µm$/.test(document.querySelector('[data-testid=metric-ate]')?.textContent ?? ''),
    null, { timeout: 30000 },
  );
  return { srv, ctx, page };
}

/**
 * A fresh page of the dashboard served at `base` in `ctx` whose navigator reports `cores`
 * hardware threads (the tuning pool takes min(cores − 1, 4) workers), with empty local
 * storage, the run cut to `duration` seconds if given, on the Tune tab.
 */
export async function openTuneTab(ctx, base, cores, duration) {
  const page = await ctx.newPage();
  await page.addInitScript((n) => {
    Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => n });
    Object.defineProperty(WorkerNavigator.prototype, 'hardwareConcurrency', { get: () => n });
  }, cores);
  await page.goto(base + 'blank');
  await page.evaluate(() => localStorage.clear());
  await page.goto(base);
  await page.waitForFunction(
    () => /µm$/.test(document.querySelector('[data-testid=metric-ate]')?.textContent ?? ''),
    null, { timeout: 30000 },
  );
  if (duration) {
    await page.click('[data-testid=tab-run]');
    await page.fill('[data-testid="field-duration"]', duration);
    await page.press('[data-testid="field-duration"]', 'Enter');
  }
  await page.click('[data-testid=tab-tune]');
  return page;
}
