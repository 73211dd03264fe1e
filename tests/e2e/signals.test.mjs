// End-to-end test of signals that follow the controller, the reference's speed and
// acceleration, and an error plot that fits its steady part (issue #22, items 7 and 10).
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

  // PID+FF: feed-forward, P, I and D; no switching, network or sliding variable.
  await page.selectOption('[data-testid=controller-kind]', 'pid_ff');
  await settled(page);
  await page.waitForFunction(() => document.querySelector('[data-testid=plot-card-sliding]').hidden === true);
  assert.deepEqual(await legend(page, 'current-y'), ['feed-forward', 'P', 'I', 'D', 'u_y total']);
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

test("the heart's reference speed and acceleration are plotted along the run", async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  await page.selectOption('[data-testid=preset-select]', 'heart');
  await settled(page);
  const view = async (id) => (await page.getAttribute(`[data-testid=plot-${id}]`, 'data-view')).split(',').map(Number);
  await page.waitForFunction(() => document.querySelector('[data-testid=plot-ref-speed]')?.getAttribute('data-view'));
  assert.equal(await page.textContent('#plot-title-ref-speed'), 'Reference speed along the path (mm/s)');
  assert.deepEqual(await legend(page, 'ref-speed'), ['|v_d|']);
  // The heart's reference speed runs from 7.2 to 50.9 mm/s (from `xytune sim --csv`'s xd, yd
  // by central differences): the y range drawn holds that, padded; its acceleration peaks at
  // the cusp, about 43 m/s², where the path turns on the spot.
  const [, , lo, hi] = await view('ref-speed');
  assert.ok(lo <= 7.2 && hi >= 50.8 && hi < 60, `speed axis ${lo}..${hi} mm/s`);
  const [, , , ahi] = await view('ref-accel');
  assert.ok(ahi > 40000, `acceleration axis up to ${ahi} mm/s²`);
  // Pinned, the baseline's speed is drawn too.
  await page.click('[data-testid=pin-baseline]');
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=plot-card-ref-speed] .legend-item').length === 2);
  assert.deepEqual(errors, []);
  await page.close();
});
