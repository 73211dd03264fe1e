// End-to-end test of a run's health (issue #22, item 2): a run that falls apart says so in
// the metrics card, and the paper comparison does not call it an improvement.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { axeViolations, ARTIFACTS, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const health = (page) => page.getAttribute('[data-testid=run-health]', 'data-state');

test('a diverging run shows its health and the paper comparison claims no improvement', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  await page.waitForFunction(() => document.querySelector('[data-testid=run-health]')?.dataset.state === 'ok', null, { timeout: 20000 });
  assert.match(await page.textContent('[data-testid=run-health]'), /^Health: ok: largest error \d/);

  // One period of loop delay: the shipped DFCMACSMC gains lose the contour.
  await page.click('[data-testid=tab-run]');
  await page.fill('[data-testid="field-loop_delay"]', '1');
  await page.press('[data-testid="field-loop_delay"]', 'Enter');
  await steadyFragment(page);
  await page.waitForFunction(() => document.querySelector('[data-testid=run-health]')?.dataset.state === 'diverged', null, { timeout: 20000 });
  const text = await page.textContent('[data-testid=run-health]');
  assert.match(text, /^Health: diverged, saturating, weights at bound: largest error \d[\d.]* mm · [\d.]+ s at the current limit/, text);

  // The paper comparison of two diverging runs: refused, not "+x % improvement".
  await page.click('[data-testid=paper-compare]');
  await page.waitForSelector('[data-testid=paper-table]', { timeout: 30000 });
  await page.waitForSelector('[data-testid=paper-refusal]:not([hidden])', { timeout: 5000 });
  assert.match(await page.textContent('[data-testid=paper-refusal]'), /CMAC SMC and DFCMACSMC diverged .* no improvement is claimed/);
  assert.equal((await page.textContent('[data-testid=improve-ate]')).trim(), '— (diverged)');
  await page.screenshot({ path: path.join(ARTIFACTS, 'health-diverged.png') });
  assert.deepEqual(await axeViolations(page), [], 'axe violations with a diverged run');

  // Back to no delay: ok again.
  await page.fill('[data-testid="field-loop_delay"]', '0');
  await page.press('[data-testid="field-loop_delay"]', 'Enter');
  await page.waitForFunction(() => document.querySelector('[data-testid=run-health]')?.dataset.state === 'ok', null, { timeout: 20000 });
  assert.deepEqual(errors, []);
  await page.close();
});
