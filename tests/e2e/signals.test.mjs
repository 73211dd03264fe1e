// End-to-end test of signals that follow the controller and an error plot that fits its
// steady part (issue #22, items 7 and 10).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { ARTIFACTS, settled, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const legend = (page, id) =>
  page.$$eval(`[data-testid=plot-card-${id}] .legend-item span:nth-child(2)`, (els) => els.map((e) => e.textContent));
const hidden = (page, id) => page.$eval(`[data-testid=plot-card-${id}]`, (e) => e.hidden);

test('the current plots show the active controller terms only, and the error plot fits its steady part', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  // DFCMACSMC: switching and network terms; no feed-forward; a sliding variable.
  assert.deepEqual(await legend(page, 'current-x'), ['switching', 'CMAC', 'cross-coupling', 'u_x total']);
  assert.equal(await hidden(page, 'sliding'), false);

  // The start-from-rest spike (about 98 µm) would set the scale: it is left out and marked.
  const note = await page.textContent('[data-testid=error-clipped]');
  assert.match(note, /^Scaled to the steady part: \d+ spikes? above it \(▲, largest 9\d\.?\d* µm\)\.$/, note);
  await page.click('[data-testid=error-fit]');
  await page.waitForFunction(() => document.querySelector('[data-testid=error-clipped]').textContent === 'Every sample in range.');
  assert.equal(await page.getAttribute('[data-testid=error-fit]', 'aria-pressed'), 'true');
  await page.click('[data-testid=error-fit]');
  await page.waitForFunction(() => /^Scaled to the steady part/.test(document.querySelector('[data-testid=error-clipped]').textContent));

  // PID+FF: feed-forward and P + I + D; no switching, network or sliding variable.
  await page.selectOption('[data-testid=controller-kind]', 'pid_ff');
  await settled(page);
  await page.waitForFunction(() => document.querySelector('[data-testid=plot-card-sliding]').hidden === true);
  assert.deepEqual(await legend(page, 'current-y'), ['feed-forward', 'P + I + D', 'u_y total']);
  // Its quadrant glitches (about 44 µm against 2 µm) are left out of the scale too.
  assert.match(await page.textContent('[data-testid=error-clipped]'), /^Scaled to the steady part: \d+ spikes? above it \(▲, largest 4\d\.?\d* µm\)/);
  await page.screenshot({ path: path.join(ARTIFACTS, 'signals-pid.png') });

  // SMC: equivalent and switching.
  await page.selectOption('[data-testid=controller-kind]', 'smc');
  await settled(page);
  await page.waitForFunction(() => document.querySelector('[data-testid=plot-card-sliding]').hidden === false);
  assert.deepEqual(await legend(page, 'current-x'), ['equivalent', 'switching', 'cross-coupling', 'u_x total']);
  assert.deepEqual(errors, []);
  await page.close();
});
