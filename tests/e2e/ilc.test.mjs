// End-to-end test of iterative learning control in the dashboard (issue #20, item 4): a link
// with an `ilc` section shows its last trial, bit-identical to `xytune sim`, and each trial's
// indices; the section is edited, turned off and back on by undo; trial 0 pins as the
// baseline and is the run without ILC.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { ARTIFACTS, nativeXytune, settled, steadyFragment, pageWithErrors, servedDist, axeViolations } from './browser.mjs';

const env = servedDist(before, after);

/** The robustness-ilc preset, 3 s of a 3 s circle with `trials` trials, as a file and a token. */
function shortPreset(bin, trials) {
  const s = JSON.parse(execFileSync(bin, ['preset', 'robustness-ilc'], { encoding: 'utf8' }));
  s.duration = 3;
  s.time_law.period = 3;
  s.ilc.trials = trials;
  const file = path.join(ARTIFACTS, `ilc-${trials}.json`);
  fs.writeFileSync(file, JSON.stringify(s));
  return { file, token: execFileSync(bin, ['token', file], { encoding: 'utf8' }).trim() };
}

const ate = async (page) => Number(await page.getAttribute('[data-testid=metric-ate]', 'data-value'));
const trialAtes = (page) => page.$$eval('[data-testid=ilc-trials] tbody tr td:nth-child(2)', (tds) => tds.map((t) => Number(t.dataset.value)));

test('a link that learns over trials shows its last trial and each trial, as the command line does', async () => {
  const bin = nativeXytune();
  const { page, errors } = await pageWithErrors(env.ctx);
  const { token } = shortPreset(bin, 4);
  await page.goto(env.srv.base + 'blank');
  await page.evaluate(() => localStorage.clear());
  await page.goto(`${env.srv.base}#s=${token}`);
  await page.waitForFunction(() => document.querySelector('[data-testid=metric-ate]')?.dataset.value);
  await settled(page);
  const native = JSON.parse(execFileSync(bin, ['sim', '--scenario', token, '--json'], { encoding: 'utf8' }));
  assert.equal(await ate(page), native.ate_um, 'the last trial, to the bit');

  await page.click('[data-testid=tab-controller]');
  assert.ok(await page.isChecked('[data-testid=ilc-on]'));
  await page.waitForSelector('[data-testid=ilc-trials-plot]', { state: 'visible' });
  assert.deepEqual(await trialAtes(page), native.trials.map((t) => t.ate_um), 'every trial, to the bit');
  assert.match(await page.getAttribute('[data-testid=ilc-trials-plot]', 'aria-label'), /over 4 trials/);
  assert.equal(await page.inputValue('[data-testid=ilc-law]'), 'model_inverse');
  assert.equal(await page.inputValue('[data-testid="field-ilc.law.fraction"]'), '0.3');
  assert.ok(await page.isHidden('[data-testid="field-ilc.law.gain"]'));

  // Two trials instead of four: the table follows, and so does the link.
  await page.fill('[data-testid="field-ilc.trials"]', '2');
  await page.press('[data-testid="field-ilc.trials"]', 'Enter');
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=ilc-trials] tbody tr').length === 2);
  const two = await steadyFragment(page);
  const twoNative = JSON.parse(execFileSync(bin, ['sim', '--scenario', two.replace(/^#s=/, '').split('&')[0], '--json'], { encoding: 'utf8' }));
  assert.equal(twoNative.trials.length, 2);
  assert.equal(await ate(page), twoNative.ate_um);

  // Pin trial 0: the baseline is the run without ILC, and the comparison says so.
  await page.click('[data-testid=ilc-pin-first]');
  await page.waitForSelector('[data-testid=baseline-diff]');
  assert.match(await page.textContent('[data-testid=baseline-diff]'), /Iterative learning: off → on/);
  assert.equal(await page.getAttribute('[data-testid=baseline-diff]', 'data-count'), '1');

  // Off: one plain run, no table; undo brings the section back with its run.
  await page.uncheck('[data-testid=ilc-on]');
  await settled(page);
  assert.ok(await page.isHidden('[data-testid=ilc-trials-plot]'));
  assert.equal(await ate(page), twoNative.trials[0].ate_um, 'off is trial 0');
  await page.click('[data-testid=undo]');
  await settled(page);
  assert.ok(await page.isChecked('[data-testid=ilc-on]'));
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=ilc-trials] tbody tr').length === 2);
  assert.equal(await ate(page), twoNative.ate_um);

  // The P-type law shows its gain and hides the fraction; Q off hides the cut-off.
  await page.selectOption('[data-testid=ilc-law]', 'p');
  await settled(page);
  assert.ok(await page.isVisible('[data-testid="field-ilc.law.gain"]'));
  assert.ok(await page.isHidden('[data-testid="field-ilc.law.fraction"]'));
  await page.uncheck('[data-testid=ilc-q]');
  await settled(page);
  assert.ok(await page.isHidden('[data-testid="field-ilc.cutoff"]'));
  const hash = await steadyFragment(page);
  const off = JSON.parse(execFileSync(bin, ['sim', '--scenario', hash.replace(/^#s=/, '').split('&')[0], '--json'], { encoding: 'utf8' }));
  assert.equal(await ate(page), off.ate_um, 'the P-type run without Q, as the command line runs it');
  assert.deepEqual(await axeViolations(page), []);
  assert.deepEqual(errors, []);
  await page.close();
});
