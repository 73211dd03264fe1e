// End-to-end test of metrics with meaning (issue #22, item 6): each index shows its
// definition, the strip states the scoring window, the window can skip the start and stop at
// the end of the path (so a long run's rest does not dilute the ATE), and the path's colour
// scale can be locked or taken from the baseline.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { ARTIFACTS, settled, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

const ate = async (page) => Number(await page.getAttribute('[data-testid=metric-ate]', 'data-value'));
const summary = (page) => page.textContent('[data-testid=run-summary]');
const scaleText = (page) => page.textContent('[data-testid=error-scale]');

async function type(page, key, value) {
  const sel = `[data-testid="field-${key}"]`;
  await page.fill(sel, value);
  await page.press(sel, 'Enter');
  await settled(page);
}

test('every index shows its definition and the strip names the scoring window', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  const defs = await page.$$eval('.metrics-grid .metric-def', (els) => els.map((e) => e.textContent));
  assert.deepEqual(defs, ['mean E', 'std. dev. of E', 'largest E', 'RMS of E', 'mean distance to path',
    'largest distance to path', 'RMS of |u|', 'Σ|Δu| per second']);
  assert.equal(await summary(page), 'E = √(e_x² + e_y²) over 0–9.999 s: the whole run, 10000 samples');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a long run scored to the end of the path reads the ATE of the path, not of the rest', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  const pathOnly = await ate(page);
  await page.click('[data-testid=tab-run]');
  await type(page, 'duration', '30');
  const diluted = await ate(page);
  assert.ok(diluted < 0.8 * pathOnly, `30 s of the 10 s circle: ATE ${diluted} against ${pathOnly}`);
  await page.check('[data-testid=score-to-path-end]');
  await settled(page);
  await page.waitForFunction(() => /to the end of the path/.test(document.querySelector('[data-testid=run-summary]').textContent));
  const toEnd = await ate(page);
  assert.ok(Math.abs(toEnd - pathOnly) / pathOnly < 1e-3, `scored to the path end: ${toEnd} against ${pathOnly}`);
  assert.equal(await summary(page), 'E = √(e_x² + e_y²) over 0–10 s: to the end of the path, 10001 samples');

  // Skip the start from rest: fewer samples, and the spike leaves the maximum.
  const maxAll = Number(await page.getAttribute('[data-testid=metric-max]', 'data-value'));
  await type(page, 'scoring.skip', '0.5');
  assert.equal(await summary(page), 'E = √(e_x² + e_y²) over 0.5–10 s: to the end of the path, 9501 samples');
  const maxRest = Number(await page.getAttribute('[data-testid=metric-max]', 'data-value'));
  assert.ok(maxRest < maxAll, `max ${maxRest} after the start against ${maxAll}`);

  // A skip past the path's end is refused under the field, which keeps the text; the run
  // keeps the last valid window.
  const before = await ate(page);
  await page.fill('[data-testid="field-scoring.skip"]', '12');
  await page.press('[data-testid="field-scoring.skip"]', 'Enter');
  const msg = await page.textContent('[data-testid="msg-scoring.skip"]');
  assert.match(msg, /^Score from: skipping 12 s leaves nothing to score: it must be at most the end of the path \(10\.000 s\)/, msg);
  assert.equal(await page.inputValue('[data-testid="field-scoring.skip"]'), '12');
  assert.equal(await ate(page), before);

  // The window is part of the scenario: it survives the share link.
  const fragment = await steadyFragment(page);
  assert.match(decodeURIComponent(fragment), /^#s=xy1\./);
  await page.reload();
  await settled(page);
  assert.match(await summary(page), /over 0\.5–10 s: to the end of the path/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the colour scale can be locked, and taken from the baseline', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  const own = await scaleText(page);
  assert.match(own, /^≥ [\d.]+ µm$/);
  await page.click('[data-testid=pin-baseline]');
  await page.selectOption('[data-testid=error-scale-mode]', 'locked');
  // A weaker sliding surface: larger errors, and a larger scale of its own.
  await page.click('[data-testid=tab-controller]');
  await type(page, 'gains.cmac.c1', '30');
  assert.equal(await scaleText(page), own, 'locked: the scale stays');
  await page.selectOption('[data-testid=error-scale-mode]', 'run');
  await page.waitForFunction((o) => document.querySelector('[data-testid=error-scale]').textContent !== o, own);
  const worse = await scaleText(page);
  assert.ok(parseFloat(worse.slice(2)) > parseFloat(own.slice(2)), `${worse} against ${own}`);
  await page.selectOption('[data-testid=error-scale-mode]', 'baseline');
  await page.waitForFunction((o) => document.querySelector('[data-testid=error-scale]').textContent === o, own);
  await page.locator('.contour-card').screenshot({ path: path.join(ARTIFACTS, 'scale-baseline.png') });
  assert.deepEqual(errors, []);
  await page.close();
});
