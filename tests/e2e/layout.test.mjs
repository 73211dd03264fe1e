// End-to-end test of the layout as a tuning instrument (issue #22, item 1): at 1024 × 768 and
// at 1400 × 900, the gain being edited, the metrics with the run's health, the path and the
// error plot are in the viewport together, before and after an edit, with no scrolling.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { ARTIFACTS, steadyFragment, pageWithErrors, openFresh, axeViolations, servedDist } from './browser.mjs';

const env = servedDist(before, after);

/** The part of `selector`'s box inside the viewport, as a fraction of its area (0 if none). */
const inView = (page, selector) =>
  page.evaluate((sel) => {
    const el = document.querySelector(sel);
    if (!el) return -1;
    const r = el.getBoundingClientRect();
    const w = Math.max(0, Math.min(r.right, innerWidth) - Math.max(r.left, 0));
    const h = Math.max(0, Math.min(r.bottom, innerHeight) - Math.max(r.top, 0));
    return r.width * r.height > 0 ? (w * h) / (r.width * r.height) : 0;
  }, selector);

for (const [width, height] of [[1024, 768], [1400, 900]]) {
  test(`at ${width} × ${height} the gain being edited and the results are in view together`, async () => {
    const { page, errors } = await pageWithErrors(env.ctx);
    await page.setViewportSize({ width, height });
    await openFresh(page, env.srv.base);
    await page.click('[data-testid=tab-controller]');
    const c1 = '[data-testid="field-gains.cmac.c1"]';
    await page.focus(c1);
    const must = {
      'the c₁ field': c1,
      'the ATE': '[data-testid=metric-ate]',
      'the health': '[data-testid=run-health]',
      'the path': '[data-testid=contour-canvas]',
    };
    const check = async (when) => {
      assert.equal(await page.evaluate(() => scrollY), 0, `${when}: the page has not scrolled`);
      for (const [name, sel] of Object.entries(must)) {
        const f = await inView(page, sel);
        assert.ok(f >= 0.99, `${when}: ${name} is ${Math.round(f * 100)} % in view at ${width} × ${height}`);
      }
      // The error plot: at least its top half (the axis and the trace) is in view.
      const err = await inView(page, '[data-testid=plot-error]');
      assert.ok(err >= 0.5, `${when}: the error plot is ${Math.round(err * 100)} % in view`);
    };
    await check('before the edit');
    await page.fill(c1, '250');
    await page.press(c1, 'Enter');
    await steadyFragment(page);
    await check('after the edit');
    await page.screenshot({ path: path.join(ARTIFACTS, `layout-${width}x${height}.png`) });
    // Keyboard: the first Tab stop is the skip link to the gains; Enter lands on the
    // Controller tab, and the next Tab on the first gain.
    await openFresh(page, env.srv.base);
    const active = () => page.evaluate(() => document.activeElement?.dataset?.testid ?? document.activeElement?.id);
    await page.keyboard.press('Tab');
    assert.equal(await active(), 'skip-controller');
    await page.keyboard.press('Enter');
    assert.equal(await active(), 'tab-controller');
    await page.keyboard.press('Tab');
    assert.equal(await active(), 'field-gains.cmac.c1');
    // The plant's skip link opens the Plant tab.
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.focus('[data-testid=skip-plant]');
    await page.keyboard.press('Enter');
    assert.equal(await active(), 'tab-plant');
    assert.equal(await page.getAttribute('[data-testid=tab-plant]', 'aria-selected'), 'true');
    // `?` opens the shortcut sheet (not while typing in a field), Escape closes it.
    await page.keyboard.press('?');
    await page.waitForSelector('[data-testid=shortcut-sheet]:not([hidden])');
    assert.match(await page.textContent('[data-testid=shortcut-sheet]'), /Ctrl\+Z.*undo/);
    assert.deepEqual(await axeViolations(page), [], `axe violations with the shortcut sheet at ${width} × ${height}`);
    await page.keyboard.press('Escape');
    await page.waitForSelector('[data-testid=shortcut-sheet][hidden]', { state: 'attached' });
    await page.focus('[data-testid="field-plant.x.mass"]');
    await page.keyboard.press('?');
    assert.equal(await page.$eval('[data-testid=shortcut-sheet]', (e) => e.hidden), true, 'a ? typed in a field stays in the field');
    // A slider is a Tab stop and steps its value with the arrow keys.
    await page.click('[data-testid=tab-controller]');
    const before = await page.inputValue('[data-testid="field-gains.cmac.c1"]');
    await page.focus('[data-testid="slider-gains.cmac.c1"]');
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction((b) => document.querySelector('[data-testid="field-gains.cmac.c1"]').value !== b, before);
    assert.deepEqual(await axeViolations(page), [], `axe violations at ${width} × ${height}`);
    assert.deepEqual(errors, []);
    await page.close();
  });
}
