// End-to-end test of the Tune tab's robustness study (issue #17, item 4): the release build
// in real Chromium, a small study run in the tuning pool with its progress and distributions,
// its worst sample opened as the scenario (one undo step), another study cancelled, and the
// results exported as CSV.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { axeViolations, ARTIFACTS, inkedPixels, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const state = (page) => page.getAttribute('[data-testid=robust-status]', 'data-state');
const done = async (page) => Number(await page.getAttribute('[data-testid=robust-progress]', 'data-done'));
/** The scenario's part of a fragment (the study's settings follow it as `&r=…`). */
const scenarioPart = async (page) => (await steadyFragment(page)).split('&r=')[0];

test('a robustness study runs in the pool, shows each controller\'s spread, opens its worst run, and cancels', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  // A short scenario: one second of the circle.
  await page.click('[data-testid=tab-run]');
  await page.fill('[data-testid="field-duration"]', '1');
  await page.press('[data-testid="field-duration"]', 'Enter');
  const start = await scenarioPart(page);
  await page.click('[data-testid=tab-tune]');

  // Bad settings are refused, naming the problem.
  await page.fill('[data-testid=robust-mass]', '95');
  await page.press('[data-testid=robust-mass]', 'Tab');
  await page.click('[data-testid=robust-start]');
  assert.equal(await state(page), 'refused');
  assert.match(await page.textContent('[data-testid=robust-status]'), /mass must be 0 to 90 %/);

  // 12 plants × 2 controllers.
  await page.fill('[data-testid=robust-mass]', '30');
  await page.fill('[data-testid=robust-samples]', '12');
  await page.press('[data-testid=robust-samples]', 'Tab');
  await page.uncheck('[data-testid=robust-controller-pid_ff]');
  await page.uncheck('[data-testid=robust-controller-smc]');
  await page.click('[data-testid=robust-start]');
  await page.waitForFunction(() => document.querySelector('[data-testid=robust-status]').dataset.state !== 'running', null, { timeout: 60000 });
  assert.equal(await state(page), 'done', await page.textContent('[data-testid=robust-status]'));
  assert.equal(await done(page), 24);
  assert.match(await page.textContent('[data-testid=robust-progress-text]'), /^24 \/ 24 runs/);
  const rows = await page.$$eval('[data-testid^=robust-row-]', (els) => els.map((e) => [e.dataset.testid, Number(e.dataset.runs), Number(e.dataset.p95)]));
  assert.deepEqual(rows.map((r) => r[0]), ['robust-row-dfcmacsmc', 'robust-row-cmac_smc']);
  for (const [id, runs, p95] of rows) {
    assert.equal(runs, 12, id);
    assert.ok(Number.isFinite(p95) && p95 > 0, `${id}: p95 ATE ${p95}`);
  }
  assert.ok(await inkedPixels(page, 'robust-cdf-ate') > 100, 'the ATE distribution is drawn');
  assert.ok(await inkedPixels(page, 'robust-cdf-contour') > 100, 'the contour error distribution is drawn');
  assert.equal(await scenarioPart(page), start, 'the study itself does not change the scenario');
  await page.locator('[data-testid=robust-section]').screenshot({ path: path.join(ARTIFACTS, 'robustness-done.png') });
  assert.deepEqual(await axeViolations(page), [], 'axe violations of the tune tab with a study');

  // The results as CSV: a header and a row per run.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('[data-testid=robust-csv]')]);
  const csvPath = path.join(ARTIFACTS, 'robustness.csv');
  await download.saveAs(csvPath);
  const lines = fs.readFileSync(csvPath, 'utf8').trim().split('\n');
  assert.equal(lines[0], 'run,sample,controller,plant.mismatch.mass,plant.mismatch.friction,ate_um,contour_max_um,diverged');
  assert.equal(lines.length, 25);

  // Open DFCMACSMC's worst run: one step (its plant is the sampled one); undo returns.
  await page.click('[data-testid=robust-open-dfcmacsmc]');
  const opened = await scenarioPart(page);
  assert.notEqual(opened, start);
  assert.match(await page.inputValue('[data-testid=scenario-name]'), /worst of dfcmacsmc \(mass ×[\d.]+, friction ×[\d.]+\)/);
  await page.click('[data-testid=undo]');
  assert.equal(await scenarioPart(page), start, 'one undo step');

  // A large study, cancelled part way: no run is counted after Cancel.
  await page.fill('[data-testid=robust-samples]', '2000');
  await page.press('[data-testid=robust-samples]', 'Tab');
  await page.click('[data-testid=robust-start]');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=robust-progress]').dataset.done) >= 4, null, { timeout: 20000 });
  await page.click('[data-testid=robust-cancel]');
  assert.equal(await state(page), 'cancelled');
  const atCancel = await done(page);
  await page.waitForTimeout(500);
  assert.equal(await done(page), atCancel, 'no run is counted after Cancel');
  assert.ok(atCancel < 4000);
  assert.equal(await scenarioPart(page), start);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the study is part of the share link; a link with an unreadable one says so and keeps the panel', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  await page.click('[data-testid=tab-tune]');
  const plain = await steadyFragment(page);
  assert.doesNotMatch(plain, /&r=/, 'the default study is left out of the link');
  await page.fill('[data-testid=robust-samples]', '12');
  await page.press('[data-testid=robust-samples]', 'Tab');
  await page.uncheck('[data-testid=robust-controller-pid_ff]');
  await page.uncheck('[data-testid=robust-controller-smc]');
  const shared = await steadyFragment(page);
  assert.match(shared, /&r=30,30,0,12,1100$/);
  assert.equal(shared.split('&r=')[0], plain, 'the scenario is the same');
  // Settings being typed are not shared: the link drops them until they are a study.
  await page.fill('[data-testid=robust-mass]', 'lots');
  await page.press('[data-testid=robust-mass]', 'Tab');
  assert.equal(await steadyFragment(page), plain);
  await page.fill('[data-testid=robust-mass]', '30');
  await page.press('[data-testid=robust-mass]', 'Tab');
  assert.equal(await steadyFragment(page), shared);

  // The link opens the same study in a fresh page.
  const fresh = await env.ctx.newPage();
  await fresh.goto(env.srv.base + shared);
  await fresh.waitForSelector('[data-testid=run-status][data-running=false]', { state: 'attached' });
  await fresh.click('[data-testid=tab-tune]');
  assert.equal(await fresh.inputValue('[data-testid=robust-samples]'), '12');
  assert.equal(await fresh.isChecked('[data-testid=robust-controller-pid_ff]'), false);
  assert.equal(await fresh.isChecked('[data-testid=robust-controller-dfcmacsmc]'), true);
  // An unreadable study in a link: named in the banner; the scenario still opens.
  await fresh.goto(env.srv.base + 'blank');
  await fresh.goto(env.srv.base + plain + '&r=30,30,0,12,11x0');
  const banner = await fresh.waitForSelector('[data-testid=error-banner]', { timeout: 5000 });
  assert.match(await banner.textContent(), /robustness study \(r=30,30,0,12,11x0\) cannot be read: controllers '11x0' must be four 0s and 1s/);
  await fresh.click('[data-testid=tab-tune]');
  assert.equal(await fresh.inputValue('[data-testid=robust-samples]'), '50', 'the defaults');
  await fresh.close();
  assert.deepEqual(errors, []);
  await page.close();
});
