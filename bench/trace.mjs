// Scripted edits of the dashboard under a Chromium trace (CDP `Tracing`), for the profiling
// aids profile-edits.mjs and profile-frames.mjs.

const GAINS = [250, 200, 150, 120, 100, 80, 60, 90, 130, 170, 220, 300];
const DRAG_STEPS = 24;

/**
 * On an open dashboard `page` of browser context `ctx`: one untraced warm-up gain edit,
 * then, traced with the trace `categories`, either the benchmark's 12 gain edits
 * (`edits` = 'gains') or its 24 drag steps of control point 1 ('drag'). Each edit waits
 * for its redraw, then `settleMs` more (for the frames that show it). Returns the trace's
 * events and the number of edits.
 */
export async function traceEdits(page, ctx, { edits, categories, settleMs = 0 }) {
  const count = () => page.evaluate(() => window.__xytuneTimings.length);
  const edit = async (act) => {
    const n = await count();
    await act();
    await page.waitForFunction((k) => window.__xytuneTimings.length > k, n, { timeout: 10000 });
    if (settleMs) await page.waitForTimeout(settleMs);
  };
  const gain = (g) => edit(async () => {
    await page.fill('[data-testid="field-gains.cmac.c1"]', String(g));
    await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  });
  await gain(310); // warm-up, not traced

  const cdp = await ctx.newCDPSession(page);
  const events = [];
  cdp.on('Tracing.dataCollected', (e) => events.push(...e.value));
  const complete = new Promise((resolve) => cdp.once('Tracing.tracingComplete', resolve));
  await page.evaluate(() => window.scrollTo(0, 0));
  const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const [hx, hy] = (await page.getAttribute('[data-testid=contour-canvas]', 'data-handles'))
    .split(';')[1].split(',').map(Number);
  await page.mouse.move(box.x + hx, box.y + hy);
  await page.mouse.down();
  await cdp.send('Tracing.start', { categories, transferMode: 'ReportEvents' });
  let n = 0;
  if (edits === 'gains') {
    for (const g of GAINS) await gain(g);
    n = GAINS.length;
  } else {
    for (let k = 1; k <= DRAG_STEPS; k++) {
      await edit(() => page.mouse.move(box.x + hx + 2 * k, box.y + hy - 1.5 * k));
    }
    n = DRAG_STEPS;
  }
  await cdp.send('Tracing.end');
  await complete;
  await page.mouse.up();
  return { events, edits: n };
}
