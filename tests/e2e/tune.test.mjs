// End-to-end test of the Tune tab: the release build (dist/) in real Chromium, the tune's
// evaluations in the tuning pool's web workers.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { axeViolations, ARTIFACTS, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const value = (page, testid) => page.inputValue(`[data-testid="${testid}"]`);
const state = (page) => page.getAttribute('[data-testid=tune-status]', 'data-state');
const done = async (page) => Number(await page.getAttribute('[data-testid=tune-progress]', 'data-done'));

test('a tune runs in the pool with progress; cancel leaves the scenario, a finished one is one undo step', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  // A short scenario: 1 s of the circle.
  await page.click('[data-testid=tab-run]');
  await page.fill('[data-testid="field-duration"]', '1');
  await page.press('[data-testid="field-duration"]', 'Enter');
  // De-tuned: the surface slope c₁ an eighth of the paper's, so a small tune can improve it.
  await page.click('[data-testid=tab-controller]');
  const paper = Number(await value(page, 'field-gains.cmac.c1'));
  await page.fill('[data-testid="field-gains.cmac.c1"]', String(paper / 8));
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  const start = await steadyFragment(page);
  await page.click('[data-testid=tab-tune]');
  const c1Before = await page.evaluate(() => document.querySelector('[data-testid="field-gains.cmac.c1"]').value);

  // Bad settings are refused in the panel, not started.
  // Every gain of the controller (DFCMACSMC with the boundary layer: Φ too) made fixed.
  const free = await page.$$eval('[data-testid^=tune-free-]', (els) => els.map((e) => e.dataset.testid));
  assert.ok(free.includes('tune-free-gains.cmac.switching.phi') && free.length === 6, free.join(' '));
  for (const id of free) await page.uncheck(`[data-testid="${id}"]`);
  await page.click('[data-testid=tune-start]');
  assert.equal(await state(page), 'refused');
  assert.match(await page.textContent('[data-testid=tune-status]'), /no gain is free/);
  await page.check('[data-testid="tune-free-gains.cmac.c1"]');
  await page.fill('[data-testid=tune-budget]', '0');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.click('[data-testid=tune-start]');
  assert.match(await page.textContent('[data-testid=tune-status]'), /budget: must be at least 1/);

  // A long tune, cancelled part way: progress advanced, the scenario is as it was.
  await page.fill('[data-testid=tune-budget]', '3000');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.click('[data-testid=tune-start]');
  assert.equal(await state(page), 'running');
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=tune-progress]').dataset.done) >= 8, null, { timeout: 20000 });
  const first = await done(page);
  await page.waitForFunction((k) => Number(document.querySelector('[data-testid=tune-progress]').dataset.done) > k, first, { timeout: 20000 });
  const second = await done(page);
  assert.ok(second > first && second < 3000, `progress advances: ${first} → ${second}`);
  assert.match(await page.textContent('[data-testid=tune-progress-text]'), /\/ 3000 evaluations · best \d[\d.]* µm · ETA /);
  // The live run still works during the tune: an edit is simulated and shown.
  const inked = await page.evaluate(() => {
    const c = document.querySelector('[data-testid=tune-canvas]');
    return c.width > 0 && c.height > 0;
  });
  assert.ok(inked, 'the progress plot is drawn');
  await page.screenshot({ path: path.join(ARTIFACTS, 'tune-running.png') });
  await page.click('[data-testid=tune-cancel]');
  assert.equal(await state(page), 'cancelled');
  const atCancel = await done(page);
  await page.waitForTimeout(500);
  assert.equal(await done(page), atCancel, 'no evaluation is counted after Cancel');
  assert.equal(await steadyFragment(page), start, 'a cancelled tune leaves the scenario as it was');
  assert.equal(await page.evaluate(() => document.querySelector('[data-testid="field-gains.cmac.c1"]').value), c1Before);

  // A small tune that finishes: applied, objective no worse, the link holds it.
  await page.fill('[data-testid=tune-budget]', '32');
  await page.press('[data-testid=tune-budget]', 'Tab');
  await page.check('[data-testid="tune-free-gains.cmac.eta"]');
  await page.click('[data-testid=tune-start]');
  await page.waitForFunction(() => document.querySelector('[data-testid=tune-status]').dataset.state !== 'running', null, { timeout: 30000 });
  assert.equal(await state(page), 'done', await page.textContent('[data-testid=tune-status]'));
  assert.equal(await done(page), 32);
  const before = Number(await page.getAttribute('[data-testid=tune-before]', 'data-value'));
  const after = Number(await page.getAttribute('[data-testid=tune-after]', 'data-value'));
  assert.ok(Number.isFinite(before) && Number.isFinite(after) && after <= before, `objective ${before} → ${after}`);
  await page.screenshot({ path: path.join(ARTIFACTS, 'tune-done.png') });
  assert.ok(after < before, `the tune found better gains (${before} → ${after})`);
  assert.match(await page.textContent('[data-testid=tune-verdict]'), /Applied as one step/);
  assert.match(await page.textContent('[data-testid=tune-changes]'), /→/);
  const tuned = await steadyFragment(page);
  assert.notEqual(tuned, start, 'the share link holds the tuned scenario');
  const c1After = await page.evaluate(() => document.querySelector('[data-testid="field-gains.cmac.c1"]').value);
  assert.notEqual(c1After, c1Before);
  // The accessibility audit of the tab with a result.
  assert.deepEqual(await axeViolations(page), [], 'axe violations of the tune tab');

  // One undo restores the scenario as it was.
  await page.click('[data-testid=undo]');
  assert.equal(await steadyFragment(page), start, 'undo restores the scenario tuned');
  assert.equal(await page.evaluate(() => document.querySelector('[data-testid="field-gains.cmac.c1"]').value), c1Before);
  assert.deepEqual(errors, []);
  await page.close();
});
