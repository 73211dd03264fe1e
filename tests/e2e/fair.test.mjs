// End-to-end test of the Tune tab's "Fair comparison": the release build (dist/) in real
// Chromium, every controller tuned in the tuning pool's web workers, then scored.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { axeViolations, ARTIFACTS, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const state = (page) => page.getAttribute('[data-testid=fair-status]', 'data-state');
const done = async (page) => Number(await page.getAttribute('[data-testid=fair-progress]', 'data-done'));

test('the fair comparison tunes every controller, scores it on four contours, and a row applies as one undo step', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  // A short scenario: half a second of the circle.
  await page.click('[data-testid=tab-run]');
  await page.fill('[data-testid="field-duration"]', '0.5');
  await page.press('[data-testid="field-duration"]', 'Enter');
  const start = await steadyFragment(page);
  await page.click('[data-testid=tab-tune]');

  // Bad settings are refused, naming the problem; nothing starts.
  await page.fill('[data-testid=tune-budget]', 'ten');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.click('[data-testid=fair-start]');
  assert.equal(await state(page), 'refused');
  assert.match(await page.textContent('[data-testid=fair-status]'), /budget: "ten" is not a whole number/);

  // A long one, cancelled part way: the scenario is as it was.
  await page.fill('[data-testid=tune-budget]', '2000');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.click('[data-testid=fair-start]');
  assert.equal(await state(page), 'running');
  assert.ok(await page.isDisabled('[data-testid=tune-start]'), 'no tune starts during a comparison');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=fair-progress]').dataset.done) >= 4, null, { timeout: 20000 });
  assert.match(await page.textContent('[data-testid=fair-progress-text]'), /\/ 8005 evaluations · tuning CMAC SMC \(1 of 4\)/);
  await page.click('[data-testid=fair-cancel]');
  assert.equal(await state(page), 'cancelled');
  const atCancel = await done(page);
  await page.waitForTimeout(500);
  assert.equal(await done(page), atCancel, 'no evaluation is counted after Cancel');
  assert.equal(await steadyFragment(page), start, 'a cancelled comparison leaves the scenario as it was');

  // A small one that finishes: 4 controllers × 6 evaluations, then 5 rows scored.
  await page.fill('[data-testid=tune-budget]', '6');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.click('[data-testid=fair-start]');
  await page.waitForFunction(() => document.querySelector('[data-testid=fair-status]').dataset.state !== 'running', null, { timeout: 60000 });
  assert.equal(await state(page), 'done', await page.textContent('[data-testid=fair-status]'));
  assert.equal(await done(page), 4 * 6 + 5);
  const rows = await page.$$eval('[data-testid^=fair-row-]', (els) => els.map((e) => [e.dataset.testid, Number(e.dataset.ate)]));
  assert.deepEqual(rows.map((r) => r[0]), [
    'fair-row-cmac_smc', 'fair-row-dfcmacsmc', 'fair-row-dfcmacsmc_active', 'fair-row-pid_ff', 'fair-row-ablation',
  ]);
  for (const [id, ate] of rows) assert.ok(Number.isFinite(ate) && ate > 0, `${id}: average ATE ${ate}`);
  // The training contour is the scenario's own (the circle): the other three are held out.
  const heads = await page.$$eval('[data-testid=fair-table] thead th', (els) => els.map((e) => e.textContent));
  assert.deepEqual(heads.slice(1, 5), ['circle', 'bowknot*', 'heart*', 'star*']);
  assert.equal(await steadyFragment(page), start, 'the comparison itself does not change the scenario');
  await page.locator('.fair-section').screenshot({ path: path.join(ARTIFACTS, 'fair-done.png') });
  assert.deepEqual(await axeViolations(page), [], 'axe violations of the tune tab with a fair table');

  // Apply PID+FF's row: one step, the controller is PID+FF; undo brings the scenario back.
  await page.click('[data-testid=fair-apply-pid_ff]');
  assert.equal(await page.textContent('[data-testid=fair-apply-pid_ff]'), 'Applied');
  const applied = await steadyFragment(page);
  assert.notEqual(applied, start, 'the share link holds the applied row');
  assert.equal(await page.inputValue('[data-testid=controller-kind]'), 'pid_ff');
  await page.click('[data-testid=undo]');
  assert.equal(await steadyFragment(page), start, 'undo restores the scenario');
  assert.equal(await page.inputValue('[data-testid=controller-kind]'), 'dfcmacsmc');
  assert.equal(await page.textContent('[data-testid=fair-apply-pid_ff]'), 'Apply');
  assert.deepEqual(errors, []);
  await page.close();
});
