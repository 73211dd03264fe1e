// End-to-end test of the y zoom of the time plots (issue #22, item 10): the wheel over the
// y axis zooms it about the pointer, a Shift-drag zooms to a box in time and y, the lines
// left outside are marked, "Fit y" and a double-click fit again; the zoom is the plot's own.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { ARTIFACTS, pageWithErrors, openFresh, servedDist } from './browser.mjs';

const env = servedDist(before, after);

/** [t0, t1, y0, y1] drawn by plot `id`. */
const view = async (page, id) => (await page.getAttribute(`[data-testid=plot-${id}]`, 'data-view')).split(',').map(Number);
async function box(page, id) {
  const canvas = page.locator(`[data-testid=plot-${id}]`);
  // Centred: the sticky metrics strip covers the top of the viewport.
  await canvas.evaluate((e) => e.scrollIntoView({ block: 'center' }));
  return canvas.boundingBox();
}

test('the y axis zooms by wheel and by box, and fits again', async () => {
  const { page, errors } = await pageWithErrors(env.ctx);
  await openFresh(page, env.srv.base);
  const x0 = await view(page, 'position-x');
  const e0 = await view(page, 'error');
  const b = await box(page, 'position-x');

  // The wheel over the y axis labels (left margin) zooms y, not time.
  await page.mouse.move(b.x + 10, b.y + b.height / 2);
  await page.mouse.wheel(0, -100);
  await page.waitForFunction((v) => document.querySelector('[data-testid=plot-position-x]').getAttribute('data-view') !== v, x0.join(','));
  const x1 = await view(page, 'position-x');
  assert.deepEqual(x1.slice(0, 2), x0.slice(0, 2), 'time unchanged');
  assert.ok(Math.abs((x1[3] - x1[2]) / (x0[3] - x0[2]) - 0.8) < 1e-9, `y span ×0.8: ${x1} from ${x0}`);
  assert.equal(await page.isVisible('[data-testid=yfit-position-x]'), true);
  assert.deepEqual(await view(page, 'error'), e0, 'the other plots keep their y');
  await page.click('[data-testid=yfit-position-x]');
  await page.waitForFunction((v) => document.querySelector('[data-testid=plot-position-x]').getAttribute('data-view') === v, x0.join(','));
  assert.equal(await page.isVisible('[data-testid=yfit-position-x]'), false);

  // A Shift-drag box on the error plot: its time span and y range both narrow.
  const eb = await box(page, 'error');
  const from = [eb.x + eb.width * 0.4, eb.y + eb.height * 0.3];
  const to = [eb.x + eb.width * 0.7, eb.y + eb.height * 0.5];
  await page.keyboard.down('Shift');
  await page.mouse.move(...from);
  await page.mouse.down();
  await page.mouse.move(from[0] + 20, from[1] + 10, { steps: 2 });
  await page.mouse.move(...to, { steps: 4 });
  await page.mouse.up();
  await page.keyboard.up('Shift');
  await page.waitForFunction((v) => document.querySelector('[data-testid=plot-error]').getAttribute('data-view') !== v, e0.join(','));
  const e1 = await view(page, 'error');
  assert.ok(e1[1] - e1[0] < 0.5 * (e0[1] - e0[0]), `time zoomed: ${e1} from ${e0}`);
  assert.ok(e1[3] - e1[2] < 0.5 * (e0[3] - e0[2]), `y zoomed: ${e1} from ${e0}`);
  assert.ok(e1[2] > e0[2] && e1[3] < e0[3], `inside the old range: ${e1} from ${e0}`);
  assert.match(await page.textContent('[data-testid=error-clipped]'), /^Zoomed in y: \d+ excursions? outside it \(▲\)\.$/);
  await page.screenshot({ path: path.join(ARTIFACTS, 'zoom-box.png') });
  // The time zoom is shared, the y zoom is not: the position plot follows in time only.
  const x2 = await view(page, 'position-x');
  assert.deepEqual(x2.slice(0, 2), e1.slice(0, 2));
  // A double-click fits both again.
  await page.dblclick('[data-testid=plot-error]');
  await page.waitForFunction((v) => document.querySelector('[data-testid=plot-error]').getAttribute('data-view') === v, e0.join(','));
  assert.match(await page.textContent('[data-testid=error-clipped]'), /^Scaled to the steady part/);
  assert.deepEqual(errors, []);
  await page.close();
});
