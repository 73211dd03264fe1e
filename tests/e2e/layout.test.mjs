// End-to-end test of the layout as a tuning instrument (issue #22, item 1): at 1024 × 768 and
// at 1400 × 900, the gain being edited, the metrics with the run's health, the path and the
// error plot are in the viewport together, before and after an edit, with no scrolling.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { serveDist } from './serve.mjs';
import { launch, ARTIFACTS, steadyFragment, pageWithErrors, openFresh, axeViolations } from './browser.mjs';

let srv, ctx;
before(async () => {
  srv = await serveDist(path.resolve('dist'));
  ctx = await launch();
});
after(async () => {
  await ctx?.close();
  srv?.server.close();
});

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
    const { page, errors } = await pageWithErrors(ctx);
    await page.setViewportSize({ width, height });
    await openFresh(page, srv.base);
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
    // The settings come right after the toolbar: from the top of the page, Tab reaches the
    // Controller tab after the skip link and the header's twelve controls.
    await openFresh(page, srv.base);
    let stops = 0;
    for (; stops < 40; stops++) {
      await page.keyboard.press('Tab');
      if (await page.evaluate(() => document.activeElement?.dataset?.testid === 'tab-controller')) break;
    }
    assert.ok(stops + 1 <= 14, `the Controller tab is Tab stop ${stops + 1}`);
    assert.deepEqual(await axeViolations(page), [], `axe violations at ${width} × ${height}`);
    assert.deepEqual(errors, []);
    await page.close();
  });
}
