// End-to-end tests: the release build of the dashboard (dist/) in real Chromium.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { inkedPixels, prepareHeavyEdit, axeViolations, ARTIFACTS, nativeXytune, servedDist } from './browser.mjs';
import { decodeToken, encodeToken, tokenOf } from './token.mjs';

const UM = /^\d+\.\d{2} µm$/;

const env = servedDist(before, after);

/** Open the page at `hash` (or none); waits until the dashboard has rendered its metrics. */
async function open(hash = '', { clearStorage = false } = {}) {
  const page = await env.ctx.newPage();
  if (clearStorage) await clearStorageOf(page);
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(env.srv.base + hash);
  await page.waitForSelector('[data-testid=contour-canvas]', { timeout: 20000 });
  await page.waitForFunction(
    () => /µm$/.test(document.querySelector('[data-testid=metric-ate]')?.textContent ?? ''),
    null, { timeout: 20000 },
  );
  return { page, errors };
}

/** Clear the origin's localStorage from a page of the origin that does not run the app. */
async function clearStorageOf(page) {
  await page.goto(env.srv.base + 'blank');
  await page.evaluate(() => localStorage.clear());
}

/** Wait until the run shown is the current scenario's (runs happen in a worker). */
const settled = (page) =>
  page.waitForSelector('[data-testid=run-status][data-running=false]', { state: 'attached', timeout: 20000 });
/** Text of `id`; a metric is read once the run has settled. */
async function text(page, id) {
  if (/^(metric|delta)-/.test(id)) await settled(page);
  return page.textContent(`[data-testid="${id}"]`);
}
const shot = (page, name) => page.screenshot({ path: path.join(ARTIFACTS, name) });

/** Wait until the URL fragment differs from `prev` (the URL write is debounced). */
async function fragmentChange(page, prev) {
  await page.waitForFunction((p) => location.hash !== p && location.hash.startsWith('#s=xy1.'), prev, { timeout: 5000 });
  return page.evaluate(() => location.hash);
}

/**
 * The URL fragment once an edit (or a drag of several) has settled: it differs from
 * `prev`, the run shown is the scenario's, and it has not changed for twice the URL
 * debounce (on a slow machine a drag takes longer than the debounce, so the first
 * fragment written can be one of its intermediate steps).
 */
async function settledFragment(page, prev) {
  await fragmentChange(page, prev);
  let hash = await page.evaluate(() => location.hash);
  for (;;) {
    await settled(page);
    await page.waitForTimeout(500);
    const now = await page.evaluate(() => location.hash);
    if (now === hash) return hash;
    hash = now;
  }
}

/** Centre of control point `i` in page coordinates. */
async function handle(page, i) {
  const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const handles = await page.getAttribute('[data-testid=contour-canvas]', 'data-handles');
  const [x, y] = handles.split(';')[i].split(',').map(Number);
  return { x: box.x + x, y: box.y + y };
}

async function download(page, testid) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-testid="${testid}"]`)]);
  const file = path.join(ARTIFACTS, dl.suggestedFilename());
  await dl.saveAs(file);
  return file;
}

test('the wasm starts: DOM rendered, metrics shown, contour canvas not blank', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const inked = await inkedPixels(page, 'contour-canvas');
  assert.ok(inked > 500, `contour canvas has only ${inked} inked pixels`);
  for (const id of ['metric-ate', 'metric-tesd', 'metric-max', 'metric-rms', 'metric-contour-mean']) {
    assert.match(await text(page, id), UM, id);
  }
  for (const id of ['plot-position-x', 'plot-error', 'plot-current-x', 'plot-sliding']) {
    assert.ok((await inkedPixels(page, id)) > 300, `${id} is drawn`);
  }
  assert.equal(await page.locator('#boot').count(), 0, 'the loading message is gone');
  assert.match(page.url(), /#s=xy1\./, 'the scenario is in the URL');
  const timings = await page.evaluate(() => Array.isArray(window.__xytuneTimings));
  assert.ok(timings, 'window.__xytuneTimings exists');
  await shot(page, 'start.png');
  assert.deepEqual(errors, []);
  await page.close();
});

test('every preset renders and changes the point count and the run', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const counts = { circle: 7, bowknot: 7, heart: 7, star: 13 };
  const ates = new Set();
  let last = await page.getAttribute('[data-testid=metric-ate]', 'data-value');
  for (const name of ['bowknot', 'heart', 'star', 'circle']) {
    await page.selectOption('[data-testid=preset-select]', name);
    await page.waitForFunction((n) => document.querySelector('[data-testid=point-count]').textContent === `${n} control points`, counts[name]);
    const inked = await inkedPixels(page, 'contour-canvas');
    assert.ok(inked > 500, `${name}: only ${inked} inked pixels`);
    // The exact value (at two decimals bowknot and heart both read 1.64 µm), once this
    // preset's run has replaced the previous one's.
    await page.waitForFunction((prev) => {
      const v = document.querySelector('[data-testid=metric-ate]')?.dataset.value;
      return v && v !== prev;
    }, last);
    last = await page.getAttribute('[data-testid=metric-ate]', 'data-value');
    ates.add(last);
    await shot(page, `preset-${name}.png`);
  }
  assert.equal(ates.size, 4, `each preset has its own ATE: ${[...ates]}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('dragging a control point updates the URL and the ATE; the link restores it exactly', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const ate0 = await text(page, 'metric-ate');
  const hash0 = await page.evaluate(() => location.hash);
  const p = await handle(page, 1);
  await page.mouse.move(p.x, p.y);
  await page.mouse.down();
  for (let k = 1; k <= 6; k++) await page.mouse.move(p.x + 6 * k, p.y - 4 * k);
  await page.mouse.up();
  const hash1 = await settledFragment(page, hash0);
  const ate1 = await text(page, 'metric-ate');
  assert.notEqual(ate1, ate0, 'the run changed');
  assert.equal(await page.inputValue('[data-testid=point-index]'), '1', 'the dragged point is selected');
  const moved = decodeToken(tokenOf(hash1)).contour.points[1];
  assert.ok(moved[0] > 0.025 && moved[1] > 0.025, `point moved right and up: ${moved}`);
  assert.equal(await page.inputValue('[data-testid=preset-select]'), 'custom');
  await shot(page, 'drag.png');

  const fresh = await open(hash1);
  assert.equal(await text(fresh.page, 'metric-ate'), ate1, 'same ATE from the link');
  assert.equal(await text(fresh.page, 'metric-tesd'), await text(page, 'metric-tesd'));
  assert.equal(await fresh.page.evaluate(() => location.hash), hash1, 'the link is kept as is');
  assert.deepEqual([...errors, ...fresh.errors], []);
  await fresh.page.close();
  await page.close();
});

test('undo and redo: a drag is one step, a gain another, a preset a third; the runs come back exactly', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const exact = async () => { await settled(page); return page.getAttribute('[data-testid=metric-ate]', 'data-value'); };
  assert.ok(await page.isDisabled('[data-testid=undo]') && await page.isDisabled('[data-testid=redo]'));
  const hash0 = await page.evaluate(() => location.hash);
  const ate0 = await exact();
  // A drag of point 1 in eight steps: four straight sideways (y does not change), then
  // four up and to the right, with a pause longer than the history's coalescing window.
  const p = await handle(page, 1);
  await page.mouse.move(p.x, p.y);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) {
    if (k === 5) await page.waitForTimeout(1200);
    await page.mouse.move(p.x + 5 * k, p.y - (k > 4 ? 3 * (k - 4) : 0));
  }
  await page.mouse.up();
  const hash1 = await settledFragment(page, hash0);
  const ate1 = await exact();
  // A gain typed in, after a pause (so that it cannot join the drag's step in any case).
  await page.waitForTimeout(1100);
  await page.fill('[data-testid="field-gains.cmac.c1"]', '120');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  const hash2 = await settledFragment(page, hash1);
  // Then the star preset.
  await page.selectOption('[data-testid=preset-select]', 'star');
  const hash3 = await settledFragment(page, hash2);
  assert.ok(!(await page.isDisabled('[data-testid=undo]')));

  // Undo with the button: the circle comes back with the gain and the dragged point.
  await page.click('[data-testid=undo]');
  assert.equal(await settledFragment(page, hash3), hash2);
  assert.equal(await page.inputValue('[data-testid=preset-select]'), 'custom');
  // On the page (not in a text field: there Ctrl+Z is the field's own, tests/web.rs)
  // Ctrl+Z undoes the gain.
  await page.click('h1');
  await page.keyboard.press('Control+z');
  assert.equal(await settledFragment(page, hash2), hash1);
  assert.equal(await page.inputValue('[data-testid="field-gains.cmac.c1"]'), '300');
  assert.equal(await exact(), ate1, 'the run after the drag, to the last digit');
  // The whole drag is one step.
  await page.keyboard.press('Control+z');
  assert.equal(await settledFragment(page, hash1), hash0);
  assert.equal(await exact(), ate0, 'the opening run, to the last digit');
  assert.ok(await page.isDisabled('[data-testid=undo]'), 'nothing more to undo');
  // Redo twice (Ctrl+Shift+Z, Ctrl+Y), then a new edit drops what could still be redone.
  await page.keyboard.press('Control+Shift+z');
  assert.equal(await settledFragment(page, hash0), hash1);
  await page.keyboard.press('Control+y');
  assert.equal(await settledFragment(page, hash1), hash2);
  assert.ok(!(await page.isDisabled('[data-testid=redo]')));
  await page.fill('[data-testid="field-gains.cmac.eta"]', '90');
  await page.press('[data-testid="field-gains.cmac.eta"]', 'Enter');
  const hash4 = await settledFragment(page, hash2);
  assert.ok(await page.isDisabled('[data-testid=redo]'), 'a new edit ends redo');
  // A double-click on the control polygon adds a point and places it: one step. (Typing
  // in the gain scrolled the page: back to the top, where the contour is.)
  await page.evaluate(() => window.scrollTo(0, 0));
  const [a, b] = [await handle(page, 1), await handle(page, 2)];
  await page.mouse.dblclick((a.x + b.x) / 2, (a.y + b.y) / 2);
  await page.waitForFunction(() => document.querySelector('[data-testid=point-count]').textContent === '8 control points');
  const hash5 = await settledFragment(page, hash4);
  await page.click('[data-testid=undo]');
  assert.equal(await settledFragment(page, hash5), hash4, 'one undo takes the added point away');
  // Reset can be undone.
  await page.click('[data-testid=reset]');
  const hash6 = await settledFragment(page, hash4);
  await page.click('[data-testid=undo]');
  assert.equal(await settledFragment(page, hash6), hash4, 'the scenario before Reset');
  assert.deepEqual(errors, []);
  await page.close();
});

test('the undo history survives a reload of the tab, not a link; a broken one is dropped with a message', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const hash0 = await page.evaluate(() => location.hash);
  await page.selectOption('[data-testid=preset-select]', 'heart');
  const hash1 = await settledFragment(page, hash0);
  await page.fill('[data-testid="field-gains.cmac.c1"]', '120');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  const hash2 = await settledFragment(page, hash1);
  await page.click('[data-testid=undo]');
  assert.equal(await settledFragment(page, hash2), hash1);
  // Reloaded with one step to undo and one to redo: both are still there.
  await page.reload();
  await settled(page);
  assert.equal(await page.evaluate(() => location.hash), hash1);
  assert.ok(!(await page.isDisabled('[data-testid=redo]')), 'redo survives the reload');
  await page.click('[data-testid=redo]');
  assert.equal(await settledFragment(page, hash1), hash2);
  await page.click('[data-testid=undo]');
  await settledFragment(page, hash2);
  await page.click('[data-testid=undo]');
  assert.equal(await settledFragment(page, hash1), hash0, 'back to before the preset');
  assert.ok(await page.isDisabled('[data-testid=undo]'));
  // A link to another scenario opens without this tab's history.
  await page.click('[data-testid=redo]');
  await settledFragment(page, hash0);
  // (Through another page: a change of the fragment alone would not reload this one.)
  await page.goto(env.srv.base + 'blank');
  await page.goto(env.srv.base + hash2);
  await settled(page);
  assert.ok(await page.isDisabled('[data-testid=undo]') && await page.isDisabled('[data-testid=redo]'),
    'a link opens with an empty history');
  // A broken saved history (as if storage were tampered with): dropped, and said so.
  await page.evaluate(() => addEventListener('pagehide', () => sessionStorage.setItem('xytune.history.v1', '{"version":1,"past":[nan]}')));
  await page.reload();
  await settled(page);
  assert.match(await page.textContent('[data-testid=error-banner]'), /undo history could not be restored: not a saved history/);
  assert.ok(await page.isDisabled('[data-testid=undo]'));
  assert.equal(await page.evaluate(() => location.hash), hash2, 'the scenario itself is kept');
  assert.deepEqual(errors, []);
  await page.close();
});

test('touch drags move a point too (touch input through the browser, not synthetic events)', async () => {
  const { page } = await open('', { clearStorage: true });
  const hash0 = await page.evaluate(() => location.hash);
  const p = await handle(page, 3);
  // Input.dispatchTouchEvent goes through Chromium's input pipeline: touch-action, gesture
  // handling and the pointer events the browser derives from touches, as a finger would.
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: true, maxTouchPoints: 1 });
  // Up and to the left: on a page taller than the window, a finger moving up would scroll
  // it, unless the canvas claims the gesture (touch-action: none).
  const touch = (type, k) => cdp.send('Input.dispatchTouchEvent', {
    type, touchPoints: type === 'touchEnd' ? [] : [{ x: p.x - 8 * k, y: p.y - 8 * k, id: 1 }],
  });
  const before = decodeToken(tokenOf(hash0)).contour.points[3];
  await touch('touchStart', 0);
  for (let k = 1; k <= 4; k++) await touch('touchMove', k);
  await touch('touchEnd', 0);
  const hash1 = await settledFragment(page, hash0);
  const pt = decodeToken(tokenOf(hash1)).contour.points[3];
  assert.ok(pt[0] < before[0] - 0.002 && pt[1] > before[1] + 0.002, `point 3 moved left and up: ${before} → ${pt}`);
  assert.equal(await page.evaluate(() => window.scrollY), 0, 'the page did not scroll');
  await cdp.detach();
  await page.close();
});

test('corrupted and hostile links show the error banner and a working page', async () => {
  // A saved scenario (star) to fall back to.
  const { page: setup } = await open('', { clearStorage: true });
  const before = await setup.evaluate(() => location.hash);
  await setup.selectOption('[data-testid=preset-select]', 'star');
  await setup.waitForFunction(() => document.querySelector('[data-testid=point-count]').textContent === '13 control points');
  const good = tokenOf(await fragmentChange(setup, before));
  const scenario = decodeToken(good);
  await setup.close();

  const nan = structuredClone(scenario); nan.plant.x.mass = NaN;
  const nanString = structuredClone(scenario); nanString.gains.cmac.c1 = 'NaN';
  const knots = structuredClone(scenario); knots.contour.knots = [...knots.contour.knots].reverse();
  const huge = structuredClone(scenario);
  huge.contour.points = Array.from({ length: 5000 }, () => [0, 0]);
  huge.contour.weights = huge.contour.points.map(() => 1);
  const long = structuredClone(scenario);
  long.contour.points = Array.from({ length: 5000 }, (_, i) => [Math.sin(i) * 1e-2, Math.cos(i * 1.3) * 1e-2]);
  long.contour.weights = long.contour.points.map(() => 1);
  const v9 = structuredClone(scenario); v9.version = 9;
  const cases = [
    ['bad base64', 'xy1.@@not*base64@@', /base64/i],
    ['truncated', good.slice(0, Math.floor(good.length / 2)), /corrupt|truncated|base64/i],
    ['unknown token version', 'xy9.' + good.slice(4), /unknown token version/i],
    ['unknown scenario version', encodeToken(v9), /version 9/],
    ['NaN', encodeToken(nan), /plant\.x\.mass.*finite/],
    ['NaN as text', encodeToken(nanString), /gains\.cmac\.c1/],
    ['broken knots', encodeToken(knots), /knots/],
    ['huge arrays', encodeToken(huge), /5000 control points/],
    ['huge link', encodeToken(long), /longer than \d+ characters/],
    ['deflate bomb', encodeToken({ version: 1, name: 'x'.repeat(2_000_000) }), /corrupt|truncated|larger/i],
    ['garbage', 'hello%20world', /unknown token version/i],
  ];
  for (const [what, token, re] of cases) {
    const { page, errors } = await open(`#s=${token}`);
    const banner = await page.waitForSelector('[data-testid=error-banner]', { timeout: 5000 });
    const msg = await banner.textContent();
    assert.match(msg, re, `${what}: ${msg}`);
    assert.match(msg, /last saved scenario/, `${what}: falls back to the saved scenario`);
    assert.equal(await text(page, 'point-count'), '13 control points', `${what}: the saved star is shown`);
    assert.match(await text(page, 'metric-ate'), UM, `${what}: the page works`);
    assert.ok((await inkedPixels(page, 'contour-canvas')) > 500, `${what}: contour drawn`);
    if (what === 'NaN') await shot(page, 'error-banner.png');
    assert.deepEqual(errors, [], `${what}: no script errors`);
    await page.close();
  }
  // Without a saved scenario the default is shown.
  const page = await env.ctx.newPage();
  await clearStorageOf(page);
  await page.goto(env.srv.base + 'index.html#s=xy1.AAAA');
  await page.waitForSelector('[data-testid=error-banner]', { timeout: 20000 });
  assert.match(await text(page, 'error-banner'), /default scenario/);
  assert.equal(await text(page, 'point-count'), '7 control points');
  await page.close();
});

test('a typed NaN is refused under its field and never replaces the last good scenario', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const ate = await text(page, 'metric-ate');
  const hash = await page.evaluate(() => location.hash);
  await page.fill('[data-testid="field-gains.cmac.c1"]', 'NaN');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  await page.waitForFunction(() => /finite/.test(document.querySelector('[data-testid="msg-gains.cmac.c1"]').textContent));
  assert.match(await text(page, 'msg-gains.cmac.c1'), /^Surface slope c₁: “NaN” is not a finite number$/);
  await page.waitForTimeout(400);
  assert.equal(await text(page, 'metric-ate'), ate);
  assert.equal(await page.evaluate(() => location.hash), hash, 'the URL keeps the last good scenario');
  await page.reload();
  await page.waitForSelector('[data-testid=metric-ate]');
  assert.equal(await text(page, 'metric-ate'), ate, 'storage kept the last good scenario');
  assert.deepEqual(errors, []);
  await page.close();
});

test('reload and a fresh visit restore the saved scenario; reset returns to the preset', async () => {
  const { page } = await open('', { clearStorage: true });
  await page.selectOption('[data-testid=preset-select]', 'heart');
  await page.selectOption('[data-testid=controller-kind]', 'smc');
  await page.fill('[data-testid="field-gains.smc.c1"]', '80');
  await page.press('[data-testid="field-gains.smc.c1"]', 'Enter');
  await page.waitForTimeout(400);
  const ate = await text(page, 'metric-ate');
  await page.reload();
  await page.waitForSelector('[data-testid=metric-ate]');
  assert.equal(await text(page, 'metric-ate'), ate, 'reload keeps the scenario');

  const visit = await open('');
  assert.equal(await text(visit.page, 'metric-ate'), ate, 'storage restores it without a link');
  assert.equal(await visit.page.inputValue('[data-testid=preset-select]'), 'heart');
  assert.equal(await visit.page.inputValue('[data-testid=controller-kind]'), 'smc');
  assert.equal(await visit.page.inputValue('[data-testid="field-gains.smc.c1"]'), '80');
  await visit.page.click('[data-testid=reset]');
  await visit.page.waitForFunction(() => document.querySelector('[data-testid=controller-kind]').value === 'dfcmacsmc');
  assert.equal(await visit.page.inputValue('[data-testid=preset-select]'), 'heart', 'reset keeps the contour preset');
  await visit.page.close();
  await page.close();
});

test('scenario JSON export and import round-trip; a bad file is refused', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await page.selectOption('[data-testid=preset-select]', 'bowknot');
  await page.click('[data-testid=tab-plant]');
  await page.fill('[data-testid="field-plant.x.mass"]', '3.5');
  await page.press('[data-testid="field-plant.x.mass"]', 'Enter');
  const ate = await text(page, 'metric-ate');
  const file = await download(page, 'export-json');
  const json = JSON.parse(fs.readFileSync(file, 'utf8'));
  assert.equal(json.version, 1);
  assert.ok(Math.abs(json.plant.x.mass - 0.0035) < 1e-12, 'SI inside: 3.5 g = 0.0035 kg');

  await page.selectOption('[data-testid=preset-select]', 'star');
  await page.waitForFunction((a) => document.querySelector('[data-testid=metric-ate]').textContent !== a, ate);
  await page.setInputFiles('[data-testid=import-json]', file);
  await page.waitForFunction((a) => document.querySelector('[data-testid=metric-ate]').textContent === a, ate);
  assert.equal(await page.inputValue('[data-testid=preset-select]'), 'bowknot');
  assert.equal(await page.inputValue('[data-testid="field-plant.x.mass"]'), '3.5');

  const broken = structuredClone(json); broken.contour.weights[2] = -1;
  await page.setInputFiles('[data-testid=import-json]', {
    name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(broken)),
  });
  await page.waitForSelector('[data-testid=error-banner]');
  assert.match(await text(page, 'error-banner'), /broken\.json.*weights\[2\]/);
  assert.equal(await text(page, 'metric-ate'), ate, 'the current scenario is kept');

  // Drag a scenario file from disk and drop it on the page, through Chromium's drag and
  // drop (Input.dispatchDragEvent with a file path), not a synthetic DragEvent.
  const dropped = structuredClone(json); dropped.name = 'dropped scenario'; dropped.gains.cmac.eta = 50;
  const dropFile = path.join(ARTIFACTS, 'dropped.json');
  fs.writeFileSync(dropFile, JSON.stringify(dropped));
  const cdp = await page.context().newCDPSession(page);
  const at = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const data = { items: [], files: [dropFile], dragOperationsMask: 1 };
  for (const type of ['dragEnter', 'dragOver', 'drop']) {
    await cdp.send('Input.dispatchDragEvent', { type, x: at.x + 20, y: at.y + 20, data });
  }
  await cdp.detach();
  await page.waitForFunction(() => document.querySelector('[data-testid=scenario-name]').value === 'dropped scenario');
  assert.equal(await page.inputValue('[data-testid="field-gains.cmac.eta"]'), '50');
  assert.equal(await page.locator('[data-testid=error-banner]').count(), 0, 'a good import clears the import error');
  assert.deepEqual(errors, []);
  await page.close();
});

test('a heavy run happens off the main thread: the page paints and takes edits while it runs', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await prepareHeavyEdit(page);
  await page.press('[data-testid="field-duration"]', 'Enter');
  await page.waitForSelector('[data-testid=run-status][data-running=true]', { state: 'attached' });
  const started = await page.evaluate(() => performance.now());
  // A run this long says so (after state::SLOW_RUN); a quick one would not.
  await page.waitForSelector('[data-testid=run-status].slow', { timeout: 5000 });
  assert.equal(await text(page, 'run-status'), 'updating…');
  // An edit during the run is taken at once; the run after it is of the newest scenario.
  await page.click('[data-testid=tab-controller]');
  await page.fill('[data-testid="field-gains.cmac.c1"]', '250');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  assert.equal(await page.inputValue('[data-testid="field-gains.cmac.c1"]'), '250');
  await settled(page);
  const ended = await page.evaluate(() => performance.now());
  const frames = await page.evaluate(([a, b]) => window.__frames.filter((t) => t > a && t < b).length, [started, ended]);
  assert.ok(frames >= 10, `only ${frames} frames painted during ${(ended - started).toFixed(0)} ms of runs`);
  assert.match(await text(page, 'run-summary'), /over 0–199\.999 s: the whole run, 200000 samples/);
  assert.equal(await page.getAttribute('[data-testid=run-status]', 'data-runner'), 'worker');
  let shared;
  for (let i = 0; i < 50 && shared?.gains.cmac.c1 !== 250; i++) {
    await page.waitForTimeout(100);
    shared = decodeToken(tokenOf(await page.evaluate(() => location.hash)));
  }
  assert.equal(shared.gains.cmac.c1, 250, 'the newest scenario is the one shared');
  assert.equal(shared.duration, 200);
  assert.match(await text(page, 'metric-ate'), UM);
  assert.deepEqual(errors, []);
  await page.close();
});

test('trace CSV export has the trace header; a run-log CSV imports as an overlay', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const file = await download(page, 'export-csv');
  const lines = fs.readFileSync(file, 'utf8').trimEnd().split('\n');
  assert.ok(lines[0].startsWith('t,xd,yd,x,y,ex,ey,ux,uy'), lines[0]);
  assert.equal(lines.length, 10001, 'header + one row per control period');
  assert.equal(lines[1].split(',').length, lines[0].split(',').length);

  // A "measured" log: the exported run with the X position offset by 20 µm.
  const cols = lines[0].split(',');
  const ix = cols.indexOf('x');
  const log = [lines[0], ...lines.slice(1).map((l) => {
    const c = l.split(',');
    c[ix] = String(Number(c[ix]) + 20e-6);
    return c.join(',');
  })].join('\n');
  await page.setInputFiles('[data-testid=import-csv]', {
    name: 'stage-log.csv', mimeType: 'text/csv', buffer: Buffer.from(log),
  });
  await page.waitForSelector('[data-testid=clear-log]');
  assert.match(await text(page, 'clear-log'), /stage-log\.csv/);
  const legend = await page.textContent('.plot-card:has([data-testid=plot-position-x]) .legend');
  assert.match(legend, /x log/);
  await page.locator('.plot-grid').screenshot({ path: path.join(ARTIFACTS, 'log-overlay.png') });

  await page.setInputFiles('[data-testid=import-csv]', {
    name: 'junk.csv', mimeType: 'text/csv', buffer: Buffer.from('a,b\n1,2\n'),
  });
  await page.waitForSelector('[data-testid=error-banner]');
  assert.match(await text(page, 'error-banner'), /junk\.csv.*column/);
  await page.click('[data-testid=clear-log]');
  await page.waitForSelector('[data-testid=clear-log]', { state: 'detached' });
  assert.deepEqual(errors, []);
  await page.close();
});

test('each plot downloads as PNG', async () => {
  const { page } = await open('', { clearStorage: true });
  for (const id of ['png-error', 'png-contour']) {
    const file = await download(page, id);
    const head = fs.readFileSync(file).subarray(0, 8);
    assert.deepEqual([...head], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a], `${id} is a PNG`);
  }
  await page.close();
});

test('time zoom, pan and cursor', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const whole = await text(page, 'time-window');
  await page.click('[data-testid=zoom-in]');
  const zoomed = await text(page, 'time-window');
  assert.notEqual(zoomed, whole);
  const plot = page.locator('[data-testid=plot-error]');
  await plot.scrollIntoViewIfNeeded();
  const box = await plot.boundingBox();
  await page.mouse.move(box.x + box.width * 0.6, box.y + box.height / 2);
  await page.mouse.wheel(0, -300);
  await page.waitForFunction((z) => document.querySelector('[data-testid=time-window]').textContent !== z, zoomed);
  assert.match(await text(page, 'cursor-readout'), /s$/, 'hovering set the cursor');
  const beforePan = await text(page, 'time-window');
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2, { steps: 4 });
  await page.mouse.up();
  assert.notEqual(await text(page, 'time-window'), beforePan, 'drag pans');
  await plot.focus();
  await page.keyboard.press('0');
  assert.equal(await text(page, 'time-window'), whole, '0 resets the zoom');
  await page.fill('[data-testid=time-cursor]', '2.5');
  assert.equal(await text(page, 'cursor-readout'), '2.500 s');
  await shot(page, 'cursor.png');
  assert.deepEqual(errors, []);
  await page.close();
});

test('contour zoom and pan change the view, not the scenario; a drag in a zoomed view is finer', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const hash0 = await page.evaluate(() => location.hash);
  const ate0 = await text(page, 'metric-ate');
  const view = () => text(page, 'contour-view');
  const handles = async () => (await page.getAttribute('[data-testid=contour-canvas]', 'data-handles'))
    .split(';').map((h) => h.split(',').map(Number));
  /** CSS px per cm: points 0 (2.5, 0) and 1 (2.5, 2.5) of the circle are 2.5 cm apart. */
  const pxPerCm = async () => { const h = await handles(); return Math.abs(h[0][1] - h[1][1]) / 2.5; };
  /** Wait until the contour has been redrawn with handles other than `before`. */
  const redrawn = (before) => page.waitForFunction(
    (b) => document.querySelector('[data-testid=contour-canvas]').getAttribute('data-handles') !== b,
    before.map((h) => h.join(',')).join(';'));
  assert.equal(await view(), 'whole contour');
  assert.ok(await page.isDisabled('[data-testid=contour-fit]'), 'Fit is off while the view fits');
  const scale0 = await pxPerCm();

  // The wheel zooms about the pointer: point 1 stays under it, the scale grows 1/0.8 per notch.
  const p1 = await handle(page, 1);
  await page.mouse.move(p1.x, p1.y);
  let before = await handles();
  for (let k = 0; k < 3; k++) await page.mouse.wheel(0, -100);
  await page.waitForFunction(() => /wide$/.test(document.querySelector('[data-testid=contour-view]').textContent));
  await page.waitForFunction((s) => {
    const h = document.querySelector('[data-testid=contour-canvas]').getAttribute('data-handles').split(';').map((x) => x.split(',').map(Number));
    return Math.abs(h[0][1] - h[1][1]) / 2.5 > s * 1.9;
  }, scale0);
  const scale1 = await pxPerCm();
  assert.ok(Math.abs(scale1 / scale0 - 1 / 0.8 ** 3) < 0.02, `three notches zoom ×${(scale1 / scale0).toFixed(3)}`);
  const q1 = await handle(page, 1);
  assert.ok(Math.hypot(q1.x - p1.x, q1.y - p1.y) < 1.5, `point 1 stayed under the pointer: ${q1.x - p1.x}, ${q1.y - p1.y}`);
  assert.match(await view(), /^[\d.]+ cm wide$/);
  assert.equal(await page.evaluate(() => location.hash), hash0, 'zooming does not change the scenario');

  // Dragging the background pans: every point moves with the pointer.
  const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const start = { x: box.x + box.width * 0.5, y: box.y + box.height * 0.75 };
  const far = (await handles()).every(([x, y]) => Math.hypot(box.x + x - start.x, box.y + y - start.y) > 25);
  assert.ok(far, 'the pan starts on the background');
  before = await handles();
  await page.mouse.move(start.x, start.y);
  await page.mouse.down();
  await page.mouse.move(start.x - 60, start.y + 40, { steps: 5 });
  await page.mouse.up();
  await redrawn(before);
  const after = await handles();
  for (let i = 0; i < after.length; i++) {
    assert.ok(Math.abs(after[i][0] - before[i][0] + 60) < 1.5 && Math.abs(after[i][1] - before[i][1] - 40) < 1.5,
      `point ${i} moved with the pan: ${after[i]} from ${before[i]}`);
  }
  assert.equal(await page.evaluate(() => location.hash), hash0, 'panning does not change the scenario');
  assert.equal(await text(page, 'metric-ate'), ate0);

  // A drag of point 1 in the zoomed view moves it by the pixels over the zoomed scale.
  const p = await handle(page, 1);
  await page.mouse.move(p.x, p.y);
  await page.mouse.down();
  for (let k = 1; k <= 4; k++) await page.mouse.move(p.x + 10 * k, p.y);
  await page.mouse.up();
  const hash1 = await settledFragment(page, hash0);
  const moved = decodeToken(tokenOf(hash1)).contour.points[1];
  const box1 = await page.locator('[data-testid=contour-canvas]').boundingBox();
  assert.deepEqual([box1.x, box1.y], [box.x, box.y], 'the page did not shift when the contour became custom');
  const expected = 0.025 + 40 / scale1 / 100;
  assert.ok(Math.abs(moved[0] - expected) < 1.5 / scale1 / 100, `x ${moved[0]} m, expected ${expected} m`);
  assert.ok(Math.abs(moved[1] - 0.025) < 1.5 / scale1 / 100, `y stays: ${moved[1]}`);
  assert.match(await view(), /^[\d.]+ cm wide$/, 'the zoom outlives the drag');

  // The wheel at point 0, where the run starts (its largest error), down to µm: the
  // actual path is drawn there, inside the plot area only. Then buttons, keys and Fit.
  const p0 = await handle(page, 0);
  await page.mouse.move(p0.x, p0.y);
  for (let k = 0; k < 16; k++) await page.mouse.wheel(0, -100);
  await page.waitForFunction(() => /µm wide$/.test(document.querySelector('[data-testid=contour-view]').textContent));
  await page.waitForFunction(() => Number(document.querySelector('[data-testid=contour-canvas]').getAttribute('data-view').split(',')[1])
    - Number(document.querySelector('[data-testid=contour-canvas]').getAttribute('data-view').split(',')[0]) < 0.1);
  assert.ok((await inkedPixels(page, 'contour-canvas')) > 500, 'the zoomed view shows the path');
  // Nothing coloured in the top and right margins (12 and 14 CSS px): the path is clipped.
  const spill = await page.evaluate(() => {
    const c = document.querySelector('[data-testid=contour-canvas]');
    const k = c.width / c.getBoundingClientRect().width;
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let y = 0; y < c.height; y++) {
      for (let x = 0; x < c.width; x++) {
        if (y >= Math.floor(11 * k) && x < c.width - Math.ceil(13 * k)) continue;
        const i = 4 * (y * c.width + x);
        if (Math.abs(d[i] - d[i + 1]) + Math.abs(d[i + 1] - d[i + 2]) > 60) n++;
      }
    }
    return n;
  });
  assert.equal(spill, 0, 'coloured pixels outside the plot area');
  // The parts of the reference out of view are not drawn along the view's edges: on the
  // row just inside the top edge only where the path crosses it has the reference colour.
  const edge = await page.evaluate(() => {
    const c = document.querySelector('[data-testid=contour-canvas]');
    const k = c.width / c.getBoundingClientRect().width;
    const y = Math.floor(12 * k) + 1;
    const [x0, x1] = [Math.ceil(54 * k), c.width - Math.ceil(16 * k)];
    const d = c.getContext('2d').getImageData(x0, y, x1 - x0, 1).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 100) + Math.abs(d[i + 1] - 116) + Math.abs(d[i + 2] - 139) < 30) n++;
    }
    return n / (x1 - x0);
  });
  assert.ok(edge < 0.1, `${(100 * edge).toFixed(0)} % of the top edge has the reference colour`);
  await shot(page, 'contour-zoom.png');
  const deep = await view();
  await page.click('[data-testid=contour-zoom-in]');
  assert.notEqual(await view(), deep, 'Zoom in');
  await page.click('[data-testid=contour-zoom-out]');
  const out = await view();
  await page.locator('[data-testid=contour-canvas]').focus();
  await page.keyboard.press('i');
  assert.notEqual(await view(), out, 'i zooms in');
  await page.keyboard.press('0');
  assert.equal(await view(), 'whole contour', '0 fits');
  await page.keyboard.press('o');
  assert.match(await view(), /wide$/, 'o zooms out');
  await page.click('[data-testid=contour-fit]');
  assert.equal(await view(), 'whole contour');
  // Fit shows every point again (the contour has grown by the drag, so not at scale0).
  await page.waitForFunction(() => {
    const c = document.querySelector('[data-testid=contour-canvas]');
    const r = c.getBoundingClientRect();
    return c.getAttribute('data-handles').split(';').every((h) => {
      const [x, y] = h.split(',').map(Number);
      return x > 0 && x < r.width && y > 0 && y < r.height;
    });
  });
  assert.ok((await pxPerCm()) < scale1 / 1.5, 'Fit zooms back out');

  // A preset fits the view again.
  await page.keyboard.press('i');
  await page.selectOption('[data-testid=preset-select]', 'star');
  assert.equal(await view(), 'whole contour', 'a new scenario fits again');
  assert.deepEqual(errors, []);
  await page.close();
});

test('two fingers pinch the contour view about them and pan it with them (touch through the browser)', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const hash0 = await page.evaluate(() => location.hash);
  const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const handles = async () => (await page.getAttribute('[data-testid=contour-canvas]', 'data-handles'))
    .split(';').map((h) => h.split(',').map(Number));
  /** CSS px per cm: points 0 (2.5, 0) and 1 (2.5, 2.5) of the circle are 2.5 cm apart. */
  const pxPerCm = async () => { const h = await handles(); return Math.abs(h[0][1] - h[1][1]) / 2.5; };
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setTouchEmulationEnabled', { enabled: true, maxTouchPoints: 2 });
  /** Two fingers from `a` to `b` (each [[x, y], [x, y]] in page px), in `steps` moves. */
  const pinch = async (a, b, steps = 6) => {
    const at = (k) => a.map(([x, y], i) => ({ x: x + (b[i][0] - x) * k / steps, y: y + (b[i][1] - y) * k / steps, id: i + 1 }));
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: at(0) });
    for (let k = 1; k <= steps; k++) await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: at(k) });
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
    // Until the canvas shows the view the last move set (it is redrawn in a frame).
    await page.waitForFunction(async () => {
      const el = document.querySelector('[data-testid=contour-canvas]');
      const v = el.getAttribute('data-view');
      await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      return el.getAttribute('data-view') === v;
    });
  };
  // About a spot up and left of the circle's centre, away from every point (the
  // background): fingers 80 px → 160 px apart.
  const c = { x: box.x + box.width * 0.45, y: box.y + box.height * 0.35 };
  assert.ok((await handles()).every(([x, y]) => Math.hypot(box.x + x - c.x, box.y + y - c.y) > 70), 'the fingers start on the background');
  const scale0 = await pxPerCm();
  const h0 = await handles();
  await pinch([[c.x - 40, c.y], [c.x + 40, c.y]], [[c.x - 80, c.y], [c.x + 80, c.y]]);
  const scale1 = await pxPerCm();
  assert.ok(Math.abs(scale1 / scale0 - 2) < 0.03, `the pinch zoomed ×${(scale1 / scale0).toFixed(3)}`);
  // What was under the fingers' midpoint is still there: each point moved away from it twice as far.
  const h1 = await handles();
  for (const i of [0, 1, 3]) {
    const [x0, y0] = [h0[i][0] + box.x - c.x, h0[i][1] + box.y - c.y];
    const [x1, y1] = [h1[i][0] + box.x - c.x, h1[i][1] + box.y - c.y];
    assert.ok(Math.hypot(x1 - 2 * x0, y1 - 2 * y0) < 2, `point ${i}: ${[x0, y0]} → ${[x1, y1]}`);
  }
  assert.match(await text(page, 'contour-view'), /^[\d.]+ cm wide$/);
  // Both fingers moved 30 px right and 20 px up together: a pan by as much, no zoom.
  await pinch([[c.x - 50, c.y], [c.x + 50, c.y]], [[c.x - 20, c.y - 20], [c.x + 80, c.y - 20]]);
  const h2 = await handles();
  assert.ok(Math.abs((await pxPerCm()) / scale1 - 1) < 0.01, 'a pan keeps the scale');
  for (const i of [0, 1, 3]) {
    assert.ok(Math.hypot(h2[i][0] - h1[i][0] - 30, h2[i][1] - h1[i][1] + 20) < 1.5, `point ${i} panned with the fingers`);
  }
  assert.equal(await page.evaluate(() => location.hash), hash0, 'pinching does not change the scenario');
  assert.equal(await page.evaluate(() => window.scrollY), 0, 'the page did not scroll or zoom');
  await page.locator('.contour-card').screenshot({ path: path.join(ARTIFACTS, 'contour-pinch.png') });
  await cdp.detach();
  assert.deepEqual(errors, []);
  await page.close();
});

test('paper comparison and a pinned baseline', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await page.click('[data-testid=paper-compare]');
  await page.waitForSelector('[data-testid=paper-table]');
  for (const id of ['improve-ate', 'improve-tesd', 'improve-chattering']) {
    assert.match(await text(page, id), /^[+−±]\d+\.\d %$/, id);
  }
  const png = fs.readFileSync(await download(page, 'png-paper'));
  assert.deepEqual([...png.subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47], 'the comparison chart downloads as PNG');
  assert.ok(png.length > 2000, `the comparison PNG has a chart (${png.length} bytes)`);
  await page.click('[data-testid=pin-baseline]');
  await page.waitForSelector('[data-testid=baseline-table]');
  await page.fill('[data-testid="field-gains.cmac.c1"]', '100');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  await page.waitForSelector('[data-testid=delta-ate]');
  assert.match(await text(page, 'delta-ate'), /µm.*vs baseline/);
  assert.ok(await page.isVisible('.stale'), 'the comparison says it is outdated');
  // Both tables fit their columns: nothing is cut off or needs a sideways scroll.
  const overflow = await page.$$eval('.compare-col', (cols) =>
    cols.map((c) => c.scrollWidth - c.clientWidth));
  assert.deepEqual(overflow, overflow.map(() => 0), `columns overflow by ${overflow} px`);
  await page.locator('.compare-card').screenshot({ path: path.join(ARTIFACTS, 'comparison.png') });
  await shot(page, 'baseline.png');
  assert.deepEqual(errors, []);
  await page.close();
});

test('dark theme and laptop width', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.className), 'skip-link', 'the skip link comes first');
  await page.click('[data-testid=theme-toggle]');
  assert.equal(await page.getAttribute('html', 'data-theme'), 'dark');
  await page.waitForTimeout(100);
  assert.ok((await inkedPixels(page, 'contour-canvas')) > 500);
  await shot(page, 'dark.png');
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.waitForTimeout(150);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 0, `no horizontal scrolling at 1280 px (${overflow} px)`);
  await shot(page, 'laptop-1280-dark.png');
  await page.click('[data-testid=theme-toggle]');
  await page.setViewportSize({ width: 1024, height: 768 });
  await page.waitForTimeout(150);
  assert.ok((await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth)) <= 0);
  await page.screenshot({ path: path.join(ARTIFACTS, 'narrow-1024.png'), fullPage: true });

  assert.deepEqual(errors, []);
  await page.close();
});

test('axe-core finds no accessibility violations in either theme, any tab, a comparison or an error', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const found = {};
  const audit = async (state, on = page) => {
    await settled(on);
    const v = await axeViolations(on);
    if (v.length) found[state] = v;
  };
  for (const tab of ['controller', 'plant', 'disturbance', 'run', 'tune']) {
    await page.click(`[data-testid=tab-${tab}]`);
    await audit(`light, ${tab} tab`);
  }
  // The point editor with a point selected (its nudge buttons enabled).
  await page.click('[data-testid=tab-controller]');
  const p = await handle(page, 2);
  await page.mouse.click(p.x, p.y);
  await page.click('[data-testid=paper-compare]');
  await page.waitForSelector('[data-testid=paper-table]');
  await page.click('[data-testid=pin-baseline]');
  await page.waitForSelector('[data-testid=baseline-table]');
  await page.fill('[data-testid="field-gains.cmac.c1"]', '100');
  await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
  await page.waitForSelector('[data-testid=delta-ate]');
  await audit('light, paper comparison and baseline with deltas');
  await page.click('[data-testid=theme-toggle]');
  assert.equal(await page.getAttribute('html', 'data-theme'), 'dark');
  await page.waitForTimeout(150);
  await audit('dark, paper comparison and baseline with deltas');
  await page.close();
  // A rejected link: the banner over the default scenario.
  const { page: bad, errors: badErrors } = await open('#s=xy1.%%%not-base64', { clearStorage: true });
  await bad.waitForSelector('[data-testid=error-banner]');
  await audit('light, error banner', bad);
  // The audit can fail: an input without a label is a violation it reports.
  await bad.evaluate(() => document.querySelector('main, body').append(document.createElement('input')));
  assert.match((await axeViolations(bad)).join('\n'), /^label: /m, 'axe reports an unlabelled input');
  await bad.close();
  assert.deepEqual(found, {}, 'axe violations by state');
  assert.deepEqual([...errors, ...badErrors], []);
});

/** The native `xytune` binary built by `make test`'s native stage (or a release build). */
test('the browser and the native command give bit-identical metrics for the same link', async () => {
  const { execFileSync } = await import('node:child_process');
  const bin = nativeXytune();
  const robust = {};
  for (const preset of ['circle', 'star', 'robustness', 'robustness-ccc']) {
    const file = path.join(ARTIFACTS, `native-${preset}.json`);
    fs.writeFileSync(file, execFileSync(bin, ['preset', preset], { encoding: 'utf8' }));
    const token = execFileSync(bin, ['token', file], { encoding: 'utf8' }).trim();
    const { page, errors } = await open(`#s=${token}`, { clearStorage: true });
    const native = JSON.parse(execFileSync(bin, ['sim', '--scenario', token, '--json'], { encoding: 'utf8' }));
    for (const [id, key] of [['metric-ate', 'ate_um'], ['metric-tesd', 'tesd_um']]) {
      await page.waitForFunction((i) => document.querySelector(`[data-testid=${i}]`)?.dataset.value, id);
      await settled(page);
      const inBrowser = Number(await page.getAttribute(`[data-testid=${id}]`, 'data-value'));
      assert.equal(inBrowser, native[key], `${preset} ${key}: browser ${inBrowser} vs native ${native[key]}`);
    }
    // The page runs the link it opens; edits run in the simulation worker. Switch the
    // controller away and back: the worker's run is bit-identical too.
    const kind = await page.inputValue('[data-testid=controller-kind]');
    const other = await page.$eval('[data-testid=controller-kind]', (el, k) => [...el.options].map((o) => o.value).find((v) => v !== k), kind);
    await page.selectOption('[data-testid=controller-kind]', other);
    await settled(page);
    await page.selectOption('[data-testid=controller-kind]', kind);
    await settled(page);
    assert.equal(await page.getAttribute('[data-testid=run-status]', 'data-runner'), 'worker', 'edits run in the worker');
    assert.equal(Number(await page.getAttribute('[data-testid=metric-ate]', 'data-value')), native.ate_um, `${preset}: the worker's ATE`);
    if (preset === 'robustness') robust.ate = native.ate_um;
    if (preset === 'robustness-ccc') {
      // The whole trace of the worker's run, not only its ATE, equals the native one to the
      // bit (each CSV writes shortest round-trip numbers, so equal numbers are equal bits).
      const nativeCsv = path.join(ARTIFACTS, 'native-robustness-ccc.csv');
      execFileSync(bin, ['sim', '--scenario', token, '--csv', nativeCsv], { encoding: 'utf8' });
      const rows = (f) => fs.readFileSync(f, 'utf8').trim().split('\n');
      const [nat, web] = [rows(nativeCsv), rows(await download(page, 'export-csv'))];
      assert.equal(web[0], nat[0], 'same columns');
      assert.equal(web.length, nat.length, 'same samples');
      for (let i = 1; i < nat.length; i++) {
        const [a, b] = [nat[i].split(',').map(Number), web[i].split(',').map(Number)];
        assert.deepEqual(b, a, `row ${i}`);
      }
      // The cross-coupled gains are in the controller panel; both set to 0, the run is the
      // robustness preset's to the bit.
      assert.notEqual(native.ate_um, robust.ate, 'cross-coupling changes the run');
      await page.click('[data-testid=tab-controller]');
      assert.equal(await page.inputValue('[data-testid="field-gains.ccc.kd"]'), '200');
      for (const g of ['kp', 'kd']) {
        await page.fill(`[data-testid="field-gains.ccc.${g}"]`, '0');
        await page.press(`[data-testid="field-gains.ccc.${g}"]`, 'Enter');
      }
      await page.waitForFunction((a) => Number(document.querySelector('[data-testid=metric-ate]').dataset.value) === a, robust.ate);
      await settled(page);
      assert.equal(Number(await page.getAttribute('[data-testid=metric-ate]', 'data-value')), robust.ate, 'off is the robustness run');
    }
    if (preset === 'circle') {
      // Drag point 4 (its span starts half-way): the worker continues each drag step's run
      // from a checkpoint of the one before (core::rerun), and still equals a native run
      // of the resulting link from the start.
      const hash0 = await page.evaluate(() => location.hash);
      const p = await handle(page, 4);
      await page.mouse.move(p.x, p.y);
      await page.mouse.down();
      for (let k = 1; k <= 3; k++) await page.mouse.move(p.x + 5 * k, p.y + 3 * k);
      await page.mouse.up();
      const hash1 = await settledFragment(page, hash0);
      const reused = await page.evaluate(() => window.__xytuneReusedPeriods.at(-1));
      assert.ok(reused >= 2500, `the last drag step continued the run before it (${reused} periods reused)`);
      const edited = JSON.parse(execFileSync(bin, ['sim', '--scenario', tokenOf(hash1), '--json'], { encoding: 'utf8' }));
      assert.notEqual(edited.ate_um, native.ate_um, 'the drag changed the run');
      assert.equal(Number(await page.getAttribute('[data-testid=metric-ate]', 'data-value')), edited.ate_um, 'a resumed run in the worker');
      assert.equal(Number(await page.getAttribute('[data-testid=metric-tesd]', 'data-value')), edited.tesd_um);
    }
    assert.deepEqual(errors, []);
    await page.close();
  }
});

// ---- strict input, shape-preserving insertion, an unreadable saved scenario (#22) ----

/** The scenario of the page's URL. */
const scenarioOf = async (page) => decodeToken(tokenOf(await page.evaluate(() => location.href)));

/** Point of the NURBS `c` (the scenario's contour spec) at `u`: de Boor in homogeneous coordinates. */
function nurbsPoint(c, u) {
  const { degree: p, knots: t, points: P, weights: w } = c;
  const n = P.length;
  let k = p;
  while (k < n - 1 && t[k + 1] <= u) k++;
  const d = [];
  for (let j = 0; j <= p; j++) {
    const i = j + k - p;
    d.push([P[i][0] * w[i], P[i][1] * w[i], w[i]]);
  }
  for (let r = 1; r <= p; r++) {
    for (let j = p; j >= r; j--) {
      const i = j + k - p;
      const a = (u - t[i]) / (t[i + p - r + 1] - t[i]);
      for (let m = 0; m < 3; m++) d[j][m] = (1 - a) * d[j - 1][m] + a * d[j][m];
    }
  }
  return [d[p][0] / d[p][2], d[p][1] / d[p][2]];
}

/** Largest distance (m) between two contours at 10 001 evenly spaced parameters. */
function contourGap(a, b) {
  const t0 = a.knots[a.degree], t1 = a.knots[a.points.length];
  let worst = 0;
  for (let i = 0; i <= 10000; i++) {
    const u = t0 + ((t1 - t0) * i) / 10000;
    const [x0, y0] = nurbsPoint(a, u), [x1, y1] = nurbsPoint(b, u);
    worst = Math.max(worst, Math.hypot(x1 - x0, y1 - y0));
  }
  return worst;
}

const count = (xs, v) => xs.filter((x) => x === v).length;

/** Where the element `sel` is on the page (not the viewport: typing scrolls), CSS px. */
const pageBox = (page, sel) => page.evaluate((s) => {
  const r = document.querySelector(s).getBoundingClientRect();
  return { x: r.x + window.scrollX, y: r.y + window.scrollY, width: r.width, height: r.height };
}, sel);

test('typing "1,000" into Kp is refused under the field; the run keeps the previous value', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await page.selectOption('[data-testid=controller-kind]', 'pid_ff');
  await settled(page);
  const hash = await settledFragment(page, '');
  const ate = await text(page, 'metric-ate');
  const kp = '[data-testid="field-gains.pid_x.kp"]';
  const kpBefore = (await scenarioOf(page)).gains.pid_x.kp;
  const msg = '[data-testid="msg-gains.pid_x.kp"]';
  const below = await pageBox(page, '[data-testid="field-gains.pid_x.ki"]');
  await page.fill(kp, '1,000');
  await page.press(kp, 'Enter');
  await page.waitForTimeout(400);
  assert.equal((await scenarioOf(page)).gains.pid_x.kp, kpBefore, '"1,000" is not run as 1 (nor as 1000)');
  await page.waitForFunction((s) => /comma/.test(document.querySelector(s)?.textContent), msg);
  assert.match(await page.textContent(msg), /X axis: Kp: “1,000” has a comma/);
  assert.equal(await page.inputValue(kp), '1,000', 'what was typed stays');
  assert.equal(await page.getAttribute(kp, 'aria-invalid'), 'true');
  const describedBy = await page.getAttribute(kp, 'aria-describedby');
  assert.equal(await page.getAttribute(msg, 'id'), describedBy, 'the message describes the input');
  assert.deepEqual(await pageBox(page, '[data-testid="field-gains.pid_x.ki"]'), below,
    'the message does not move the layout');
  assert.equal(await page.locator('[data-testid=error-banner]').count(), 0, 'no banner: the message is at the field');
  await page.waitForTimeout(400);
  assert.equal(await page.evaluate(() => location.hash), hash, 'the scenario is unchanged');
  assert.equal((await scenarioOf(page)).gains.pid_x.kp, kpBefore);
  assert.equal(await text(page, 'metric-ate'), ate, 'the run keeps the previous value');
  // "1 000" and "1.2.3" too; a plain 1000 is taken.
  for (const typed of ['1 000', '1.2.3', '']) {
    await page.fill(kp, typed);
    await page.press(kp, 'Enter');
    await page.waitForTimeout(100);
    assert.equal(await page.getAttribute(kp, 'aria-invalid'), 'true', typed);
    assert.equal((await scenarioOf(page)).gains.pid_x.kp, kpBefore, typed);
  }
  // Escape puts the value back; the range is shown before any error.
  await page.press(kp, 'Escape');
  assert.match(await page.textContent(msg), /^valid: \d/);
  await page.fill(kp, '1000');
  await page.press(kp, 'Enter');
  await settledFragment(page, hash);
  assert.equal((await scenarioOf(page)).gains.pid_x.kp, 1000);
  assert.equal(await page.getAttribute(kp, 'aria-invalid'), 'false');
  assert.match(await page.textContent(msg), /^valid: /);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an out-of-range value is kept as typed, marked, with a message; nothing is clamped', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  const hash = await page.evaluate(() => location.hash);
  const ate = await text(page, 'metric-ate');
  const c1 = '[data-testid="field-gains.cmac.c1"]';
  const msg = '[data-testid="msg-gains.cmac.c1"]';
  const before = (await scenarioOf(page)).gains.cmac.c1;
  const next = await pageBox(page, '[data-testid="field-gains.cmac.eta"]');
  for (const [typed, re] of [['-5', /^Surface slope c₁ must be at least 0 1\/s$/], ['1e12', /^Surface slope c₁ must be at most \d+ 1\/s$/]]) {
    await page.fill(c1, typed);
    await page.press(c1, 'Enter');
    await page.waitForTimeout(300);
    assert.equal((await scenarioOf(page)).gains.cmac.c1, before, `${typed}: not clamped into the run`);
    await page.waitForFunction((s) => /must be/.test(document.querySelector(s)?.textContent), msg);
    assert.match(await page.textContent(msg), re, typed);
    assert.equal(await page.inputValue(c1), typed, 'what was typed stays');
    assert.equal(await page.getAttribute(c1, 'aria-invalid'), 'true');
    assert.equal(await page.getAttribute(c1, 'aria-describedby'), await page.getAttribute(msg, 'id'));
    assert.deepEqual(await pageBox(page, '[data-testid="field-gains.cmac.eta"]'), next, 'no layout shift');
    await page.waitForTimeout(300);
    assert.equal(await page.evaluate(() => location.hash), hash, `${typed}: not applied`);
    assert.equal((await scenarioOf(page)).gains.cmac.c1, before);
    assert.equal(await text(page, 'metric-ate'), ate);
    assert.doesNotMatch(await text(page, 'status'), /clamp/);
  }
  await page.locator(msg).scrollIntoViewIfNeeded();
  await shot(page, 'field-refused.png');
  // Escape in the field puts the current value back.
  await page.press(c1, 'Escape');
  assert.equal(await page.inputValue(c1), String(before));
  assert.equal(await page.getAttribute(c1, 'aria-invalid'), 'false');
  assert.match(await page.textContent(msg), /^valid: 0 to \d+ 1\/s$/, 'the range, before any error');
  assert.deepEqual(errors, []);
  await page.close();
});

test('adding a point keeps the heart and its cusp; a double-click off the polygon adds none', async () => {
  const { page, errors } = await open('', { clearStorage: true });
  await page.selectOption('[data-testid=preset-select]', 'heart');
  await page.waitForFunction(() => document.querySelector('[data-testid=point-count]').textContent === '7 control points');
  let hash = await settledFragment(page, '');
  const heart = (await scenarioOf(page)).contour;
  assert.equal(count(heart.knots, 0.5), 2, 'the heart has a double knot (its cusp)');
  // "Insert after" on each of two points, then a double-click on a polygon edge.
  const p = await handle(page, 1);
  await page.mouse.click(p.x, p.y);
  await page.click('[data-testid=point-insert]');
  hash = await settledFragment(page, hash);
  let c = (await scenarioOf(page)).contour;
  assert.equal(c.points.length, 8);
  assert.ok(contourGap(heart, c) < 1e-12, `Insert after: the curve moved by ${contourGap(heart, c)} m`);
  assert.equal(count(c.knots, 0.5), 2, `the cusp's double knot stays: ${c.knots}`);
  const [a, b] = [await handle(page, 4), await handle(page, 5)];
  await page.mouse.dblclick((a.x + b.x) / 2, (a.y + b.y) / 2);
  hash = await settledFragment(page, hash);
  c = (await scenarioOf(page)).contour;
  assert.equal(c.points.length, 9);
  assert.ok(contourGap(heart, c) < 1e-12, `double-click: the curve moved by ${contourGap(heart, c)} m`);
  assert.equal(count(c.knots, 0.5), 2);
  assert.ok(c.knots.every((k, i) => i === 0 || k >= c.knots[i - 1]), 'knots non-decreasing');
  // The new point is where the double-click was (on the edge), and selected.
  const q = await handle(page, 5);
  assert.ok(Math.hypot(q.x - (a.x + b.x) / 2, q.y - (a.y + b.y) / 2) < 2, 'the new point is under the pointer');
  // Far from the polygon (the middle of the heart, 1 cm or more from every edge): nothing.
  const box = await page.locator('[data-testid=contour-canvas]').boundingBox();
  const pts = [];
  for (let i = 0; i < 9; i++) pts.push(await handle(page, i));
  const seg = (p0, p1, x, y) => {
    const dx = p1.x - p0.x, dy = p1.y - p0.y;
    const t = Math.max(0, Math.min(1, ((x - p0.x) * dx + (y - p0.y) * dy) / (dx * dx + dy * dy)));
    return Math.hypot(x - p0.x - t * dx, y - p0.y - t * dy);
  };
  let far = null;
  for (let gx = 0.2; gx <= 0.8 && !far; gx += 0.05) {
    for (let gy = 0.2; gy <= 0.8 && !far; gy += 0.05) {
      const x = box.x + box.width * gx, y = box.y + box.height * gy;
      const d = Math.min(...pts.slice(1).map((p1, i) => seg(pts[i], p1, x, y)));
      if (d > 30) far = { x, y };
    }
  }
  assert.ok(far, 'a spot away from the polygon');
  await page.mouse.dblclick(far.x, far.y);
  await page.waitForTimeout(500);
  assert.equal(await text(page, 'point-count'), '9 control points', 'no point added away from the polygon');
  assert.equal(await page.evaluate(() => location.hash), hash);
  assert.match(await text(page, 'status'), /control polygon/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an unreadable saved scenario is kept aside, named in the banner, exportable; Escape closes the banner', async () => {
  const first = await open('', { clearStorage: true });
  const bad = await scenarioOf(first.page);
  await first.page.close();
  bad.gains.cmac.c1 = NaN; // null in JSON, as serde writes it
  const nan = JSON.stringify(bad);
  const cases = [
    ['garbage', 'hello, this is not a scenario', /unknown token version/i],
    ['NaN in a field', nan, /gains\.cmac\.c1: not a finite number/],
    ['oversized', 'x'.repeat(4 * 1024 * 1024), /longer than \d+ characters/],
  ];
  for (const [what, value, reason] of cases) {
    // Stored and opened in one page: a 4 MB write reaches another page's renderer late.
    const page = await env.ctx.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    await clearStorageOf(page);
    await page.evaluate(([k, v]) => {
      localStorage.setItem(k, v);
      localStorage.setItem(k + '.unreadable', 'an earlier one');
    }, ['xytune.scenario.v1', value]);
    await page.goto(env.srv.base);
    await page.waitForSelector('[data-testid=contour-canvas]', { timeout: 20000 });
    const banner = await page.waitForSelector('[data-testid=error-banner]', { timeout: 5000 });
    const msg = await banner.textContent();
    assert.match(msg, /xytune\.scenario\.v1\.unreadable\.2/, `${what}: the key is named: ${msg}`);
    assert.match(msg, reason, `${what}: the reason: ${msg}`);
    assert.equal(await text(page, 'point-count'), '7 control points', `${what}: the default is shown`);
    const kept = await page.evaluate(() => [localStorage.getItem('xytune.scenario.v1.unreadable'), localStorage.getItem('xytune.scenario.v1.unreadable.2')]);
    assert.equal(kept[0], 'an earlier one', `${what}: an earlier one is not overwritten`);
    assert.ok(kept[1] === value, `${what}: kept unchanged`);
    if (what === 'garbage') {
      await shot(page, 'storage-kept-aside.png');
      const file = await download(page, 'export-kept');
      assert.equal(fs.readFileSync(file, 'utf8'), value, 'exported as text');
    }
    // An edit saves the working scenario; the kept text stays.
    await page.fill('[data-testid="field-gains.cmac.c1"]', '90');
    await page.press('[data-testid="field-gains.cmac.c1"]', 'Enter');
    await settled(page);
    await page.waitForTimeout(400);
    assert.ok(await page.evaluate((v) => localStorage.getItem('xytune.scenario.v1.unreadable.2') === v, value), `${what}: still kept after a save`);
    await page.keyboard.press('Escape');
    await page.waitForSelector('[data-testid=error-banner]', { state: 'detached', timeout: 2000 });
    assert.deepEqual(errors, [], what);
    await page.close();
  }
});
