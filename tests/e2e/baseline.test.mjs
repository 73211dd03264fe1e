// End-to-end test of the baseline as a record of what changed (issue #22, item 8): the
// parameters that differ are listed, a large change reads as a ratio, the baseline's path
// is drawn on the contour, and nothing of the comparison is cut off from 1024 to 1920 px.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { settled, steadyFragment, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

test('the baseline lists what changed since it and reads large changes as ratios', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  await page.click('[data-testid=pin-baseline]');
  await page.waitForSelector('[data-testid=baseline-diff]');
  assert.equal(await page.getAttribute('[data-testid=baseline-diff]', 'data-count'), '0');
  assert.match(await page.textContent('[data-testid=baseline-diff]'), /Same scenario as the baseline/);

  // Two edits: c₁ a tenth (the error grows several-fold), and backlash on X.
  await page.click('[data-testid=tab-controller]');
  await page.fill('[data-testid="field-gains.cmac.c1"]', '30');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  await page.click('[data-testid=tab-plant]');
  await page.fill('[data-testid="field-plant.x.backlash"]', '0.005');
  await page.press('[data-testid="field-plant.x.backlash"]', 'Enter');
  await steadyFragment(page);
  await settled(page);
  await page.waitForFunction(() => document.querySelector('[data-testid=baseline-diff]')?.dataset.count === '2');
  const items = await page.$$eval('[data-testid=baseline-diff] li', (els) => els.map((e) => e.textContent));
  assert.ok(items.some((t) => /^Surface slope c₁: 300 → 30 1\/s$/.test(t)), items.join(' | '));
  assert.ok(items.some((t) => /^Backlash \(current play\) \(X\): 0 → 0.005 A$/.test(t)), items.join(' | '));
  // The ATE's change: a ratio when it is more than a doubling, a percentage otherwise.
  const cells = await page.$$eval('[data-testid=baseline-table] tbody tr', (rows) =>
    rows.map((r) => [...r.querySelectorAll('th, td')].map((c) => c.textContent)));
  const ate = cells.find((r) => r[0] === 'ATE');
  const ratio = Number(ate[2].replace(/[^\d.]/g, '')) / Number(ate[1].replace(/[^\d.]/g, ''));
  if (ratio > 2) assert.match(ate[4], /^×\d/, ate.join(' | '));
  else assert.match(ate[4], /%$/, ate.join(' | '));

  // The baseline's path is drawn on the contour: pinned against none, the canvas differs.
  const pixels = () => page.$eval('[data-testid=contour-canvas]', (c) => c.toDataURL());
  const withBaseline = await pixels();
  await page.click('[data-testid=clear-baseline]');
  await settled(page);
  await page.waitForFunction((d) => document.querySelector('[data-testid=contour-canvas]').toDataURL() !== d, withBaseline);
  await page.click('[data-testid=pin-baseline]');

  // Nothing of the comparison is cut off: every cell of the table, the Δ % column last,
  // inside its card, and no page-wide horizontal scroll.
  for (const width of [1024, 1400, 1920]) {
    await page.setViewportSize({ width, height: 900 });
    await page.waitForTimeout(300);
    const fit = await page.evaluate(() => {
      const card = document.querySelector('.compare-card').getBoundingClientRect();
      const cells = [...document.querySelectorAll('[data-testid=baseline-table] th, [data-testid=baseline-table] td')];
      const out = cells.filter((c) => c.getBoundingClientRect().right > card.right + 0.5 || c.scrollWidth > c.clientWidth + 1).length;
      return { cells: cells.length, out, scroll: document.documentElement.scrollWidth - innerWidth };
    });
    assert.ok(fit.cells >= 45, `${width} px: ${fit.cells} cells`);
    assert.equal(fit.out, 0, `${width} px: ${fit.out} cells cut off`);
    assert.equal(fit.scroll, 0, `${width} px: the page scrolls sideways`);
  }
  assert.deepEqual(errors, []);
  await page.close();
});
