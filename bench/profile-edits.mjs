// Profiling aid (not a test, not a benchmark): V8 CPU profiles of the page's main thread and
// of the simulation worker over scripted edits, from a Chromium trace (CDP `Tracing`, the
// `v8.cpu_profiler` category, which samples every thread). Prints each thread's functions by
// self time and by inclusive time. Use a build that keeps wasm function names:
//
//   bash scripts/build-profiling-page.sh && node bench/profile-edits.mjs dist-prof
//
// XY_EDITS=drag (default: 24 drag steps of control point 1, as in bench-redraw.mjs) or
// XY_EDITS=gains (12 gain edits); XY_TOP=n rows per table (default 25).
import { openDashboard } from './open.mjs';
import { traceEdits } from './trace.mjs';

const EDITS = process.env.XY_EDITS ?? 'drag';
const TOP = Number(process.env.XY_TOP ?? 25);
const { srv, ctx, page } = await openDashboard(process.argv[2] ?? 'dist-prof');
const { events } = await traceEdits(page, ctx, {
  edits: EDITS,
  categories: 'disabled-by-default-v8.cpu_profiler',
});
await ctx.close();
srv.server.close();

// Thread names, then each profile's nodes and samples (a profile is one thread's).
const threads = new Map();
for (const e of events) if (e.ph === 'M' && e.name === 'thread_name') threads.set(`${e.pid}:${e.tid}`, e.args.name);
const profiles = new Map();
for (const e of events) {
  const key = `${e.pid}:${e.id}`;
  if (e.name === 'Profile') profiles.set(key, { thread: threads.get(`${e.pid}:${e.tid}`) ?? '?', nodes: new Map(), parent: new Map(), samples: [], deltas: [] });
  if (e.name !== 'ProfileChunk' || !profiles.has(key)) continue;
  const p = profiles.get(key);
  const d = e.args.data;
  for (const n of d.cpuProfile?.nodes ?? []) {
    p.nodes.set(n.id, n);
    if (n.parent !== undefined) p.parent.set(n.id, n.parent);
  }
  p.samples.push(...(d.cpuProfile?.samples ?? []));
  p.deltas.push(...(d.timeDeltas ?? []));
}
const clean = (name) => (name || '(anonymous)').replace(/::h[0-9a-f]{16}/g, '').slice(0, 130);
const table = (title, m, total) => {
  console.log(`  ${title}`);
  for (const [name, ms] of [...m.entries()].sort((a, b) => b[1] - a[1]).slice(0, TOP)) {
    console.log(`  ${ms.toFixed(1).padStart(8)} ms ${(100 * ms / total).toFixed(1).padStart(5)} %  ${name}`);
  }
};
for (const p of profiles.values()) {
  if (!/CrRendererMain|DedicatedWorker/.test(p.thread)) continue;
  const self = new Map();
  const incl = new Map();
  let busy = 0;
  p.samples.forEach((id, i) => {
    const ms = (p.deltas[i + 1] ?? 0) / 1000;
    const name = clean(p.nodes.get(id)?.callFrame?.functionName);
    if (name === '(idle)') return;
    busy += ms;
    self.set(name, (self.get(name) ?? 0) + ms);
    const seen = new Set();
    for (let cur = id; cur !== undefined; cur = p.parent.get(cur)) {
      const n = clean(p.nodes.get(cur)?.callFrame?.functionName);
      if (!seen.has(n)) { seen.add(n); incl.set(n, (incl.get(n) ?? 0) + ms); }
    }
  });
  if (busy < 1) continue;
  console.log(`\n${p.thread}: ${busy.toFixed(0)} ms busy over ${EDITS === 'gains' ? '12 gain edits' : '24 drag steps'}`);
  table('by self time', self, busy);
  table('by inclusive time', incl, busy);
}
