// End-to-end test of the units (issue #22, item 9): one length unit per kind of quantity —
// positions and paths in cm (the paper's), errors in µm, speeds and the feed profile in mm —
// the backlash said to be a current play, and the Disturbance tab's rows without a wrong axis
// name. (The unit after the last tick label of a time axis is src/plots/axes.rs's unit test.)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

test('one unit per kind of quantity, stated on every axis and field', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  // Positions are in the contour's unit.
  assert.equal(await page.textContent('[data-testid=contour-unit]'), 'x, y in cm');
  assert.equal(await page.textContent('#plot-title-position-x'), 'X position (cm)');
  assert.equal(await page.textContent('#plot-title-position-y'), 'Y position (cm)');
  assert.equal(await page.textContent('#plot-title-error'), 'Tracking error (µm)');
  // The feed profile in mm: feed, acceleration and jerk alike.
  await page.click('[data-testid=tab-run]');
  await page.selectOption('[data-testid=time-law-kind]', 'feedrate');
  const unitOf = (key) => page.$eval(`[data-testid="field-${key}"]`, (e) => e.closest('.field').querySelector('.unit')?.textContent);
  assert.deepEqual(
    [await unitOf('time_law.feed'), await unitOf('time_law.accel'), await unitOf('time_law.jerk')],
    ['mm/s', 'mm/s²', 'mm/s³'],
  );
  assert.equal(await page.inputValue('[data-testid="field-time_law.accel"]'), '200', '0.2 m/s² shown in mm/s²');
  // The backlash is a current play, said so beside the axes' table.
  await page.click('[data-testid=tab-plant]');
  assert.match(await page.textContent('#panel-plant'), /backlash is a play \(hysteresis\) on the drive's input current, in A/);
  assert.match(await page.textContent('#panel-plant'), /Backlash \(current play\)/);
  // The Disturbance tab: rows named once, the columns say the axis.
  await page.click('[data-testid=tab-disturbance]');
  const rows = await page.$$eval('#panel-disturbance .pair-label', (els) => els.map((e) => e.firstChild.textContent.trim()));
  assert.deepEqual(rows, ['Step force', 'Sine amplitude', 'Noise force σ']);
  assert.deepEqual(await page.$$eval('#panel-disturbance .pair-head span', (els) => els.map((e) => e.textContent)), ['', 'X axis', 'Y axis']);
  assert.deepEqual(errors, []);
  await page.close();
});
