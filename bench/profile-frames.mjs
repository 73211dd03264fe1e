// Profiling aid (not a test, not a benchmark): what producing the frames of scripted edits
// costs Chromium, from a trace (CDP `Tracing`). Per edit, in CPU time of the threads that do
// it: the rasterisation of the page's tiles (root layer and the others), the Skia calls
// that dominate it, the software compositor's drawing of the frame, and the renderer's
// main-frame work (style, layout, paint). Use it on a release build:
//
//   bash scripts/build-page.sh && node bench/profile-frames.mjs [dist]
//
// XY_EDITS=gains (default: 12 gain edits, as in bench-redraw.mjs) or XY_EDITS=drag (24 drag
// steps of control point 1). The trace's own overhead makes every figure larger than in
// an untraced run; compare builds with it, do not quote it as latency.
import { openDashboard } from './open.mjs';
import { traceEdits } from './trace.mjs';

const EDITS = process.env.XY_EDITS ?? 'gains';
const { srv, ctx, page } = await openDashboard(process.argv[2] ?? 'dist');
const { events, edits } = await traceEdits(page, ctx, {
  edits: EDITS,
  categories: 'devtools.timeline,cc,viz,skia,disabled-by-default-skia',
  settleMs: 150,
});
await ctx.close();
srv.server.close();

const threads = new Map();
for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') threads.set(`${e.pid}:${e.tid}`, e.args.name);
const thread = (e) => threads.get(`${e.pid}:${e.tid}`) ?? '?';
// Durations of complete events, by thread and name, per edit.
const sum = (pick) => events.filter((e) => e.ph === 'X' && e.dur && pick(e))
  .reduce((a, e) => a + e.dur / 1000, 0) / edits;
const tiles = (pick) => events.filter((e) => e.ph === 'X' && e.name === 'RasterTask' && pick(e)).length / edits;
// The page's root layer is the one most of the raster tasks draw for.
const perLayer = new Map();
for (const e of events) {
  if (e.ph !== 'X' || e.name !== 'RasterTask') continue;
  const id = e.args?.tileData?.layerId;
  perLayer.set(id, (perLayer.get(id) ?? 0) + e.dur);
}
const root = [...perLayer.entries()].sort((a, b) => b[1] - a[1])[0]?.[0];
const isRoot = (e) => e.args?.tileData?.layerId === root;
const fmt = (ms) => `${ms.toFixed(1).padStart(6)} ms`;
console.log(`frame costs per edit (${edits} ${EDITS === 'drag' ? 'drag steps' : 'gain edits'}, traced; CPU time of the threads that do them)`);
console.log(`  rasterisation, all layers   ${fmt(sum((e) => e.name === 'RasterTask'))}  (${tiles(() => true).toFixed(1)} tiles)`);
console.log(`    of which the widest layer ${fmt(sum((e) => e.name === 'RasterTask' && isRoot(e)))}  (${tiles(isRoot).toFixed(1)} tiles; layer ${root}, the page itself)`);
console.log(`    drawRRect (cards, fields)  ${fmt(sum((e) => /drawRRect/.test(e.name) && /Raster|Tile|ThreadPool/.test(thread(e))))}`);
console.log(`    drawTextBlob (text)        ${fmt(sum((e) => /drawTextBlob/.test(e.name) && /Raster|Tile|ThreadPool/.test(thread(e))))}`);
console.log(`  compositing (software)      ${fmt(sum((e) => e.name === 'SoftwareRenderer::DoDrawQuad'))}`);
console.log(`  main frame (style, layout, paint, commit) ${fmt(sum((e) => e.name === 'ProxyMain::BeginMainFrame'))}`);
console.log(`    paint                     ${fmt(sum((e) => e.name === 'Paint' && /CrRendererMain/.test(thread(e))))}`);
