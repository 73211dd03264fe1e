// Benchmark (not a test): what a canvas line's width costs Chromium to rasterise without a
// GPU. Eight 420 × 250 canvases (about a time plot's size) each get five polylines of 840
// points (two per pixel column, as the plots' min/max decimation gives them: a slow wave
// with a fast ripple, like the current plots), stroked at each width in turn, and every
// drawing is timed from its first canvas call to the end of the frame that shows it (the
// next animation frame, then a task: where Chromium rasterises the canvases). Prints the
// median over 30 drawings per width. This is why the time plots' lines are one pixel wide
// (src/plots/timeseries.rs, LINE_WIDTH).
//
//   node bench/bench-strokes.mjs
import { launch } from '../tests/e2e/browser.mjs';

const CANVASES = 8;
const LINES = 5;
const POINTS = 840;
const REPEATS = 30;
// Width in px, optionally dashed.
const STYLES = ['1', '2', '3', '1 dashed', '2 dashed', '1', '2'];

const ctx = await launch();
const page = await ctx.newPage();
await page.setContent(
  `<body style="margin:0">${'<canvas width=420 height=250></canvas>'.repeat(CANVASES)}</body>`,
);
const results = await page.evaluate(
  async ({ styles, lines, points, repeats }) => {
    const frame = () => new Promise((r) => requestAnimationFrame(() => setTimeout(r, 0)));
    const paths = Array.from({ length: lines }, (_, s) =>
      Array.from({ length: points }, (_, i) => [
        20 + i * 0.47,
        125 + 80 * Math.sin(i / 100 + s) + 10 * Math.sin(i * 1.7 + s),
      ]));
    const canvases = [...document.querySelectorAll('canvas')].map((c) => c.getContext('2d'));
    const out = [];
    for (const style of styles) {
      const [width, dashed] = style.split(' ');
      const times = [];
      for (let rep = 0; rep < repeats; rep++) {
        await frame();
        const t0 = performance.now();
        for (const g of canvases) {
          g.clearRect(0, 0, 420, 250);
          g.lineWidth = Number(width);
          g.strokeStyle = '#2563eb';
          g.setLineDash(dashed ? [6, 4] : []);
          // Moved a pixel between drawings, so that no frame repeats the one before.
          const dy = rep % 3;
          for (const p of paths) {
            g.beginPath();
            g.moveTo(p[0][0], p[0][1] + dy);
            for (const [x, y] of p) g.lineTo(x, y + dy);
            g.stroke();
          }
        }
        const script = performance.now() - t0;
        await frame();
        times.push([performance.now() - t0, script]);
      }
      times.sort((a, b) => a[0] - b[0]);
      const [total, script] = times[Math.floor(repeats / 2)];
      out.push({ style, total, script });
    }
    return out;
  },
  { styles: STYLES, lines: LINES, points: POINTS, repeats: REPEATS },
);
console.log(`${CANVASES} canvases × ${LINES} lines × ${POINTS} points, median of ${REPEATS} drawings:`);
for (const r of results) {
  console.log(
    `  ${r.style.padEnd(9)} px: first canvas call → frame shown ${r.total.toFixed(1).padStart(6)} ms` +
      ` (canvas calls ${r.script.toFixed(1)} ms)`,
  );
}
await ctx.close();
