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
