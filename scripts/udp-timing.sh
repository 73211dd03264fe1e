#!/usr/bin/env bash
# Timing over real UDP on this machine (issue #21, item 8): the circle preset run whole by
# `xytune run` against `xytune emulate` on 127.0.0.1, at each control period given (default
# 1, 0.5, 0.25 and 0.1 ms), both with SCHED_FIFO (the default). Prints one line per period:
# whether the run completed, the period error's median, p99, p99.9 and worst, the host's
# overruns and the bad cycles (replies missing or late). Not part of `make test`: it paces
# real time and its figures depend on the machine's load.
#
#   bash scripts/udp-timing.sh [PERIOD_S ...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -q --offline --release -p xytune-rig
bin=target/release/xytune
dir=$(mktemp -d)
trap 'rm -rf "$dir"; kill $(jobs -p) 2>/dev/null || true' EXIT
periods=("$@")
[ ${#periods[@]} -gt 0 ] || periods=(1e-3 5e-4 2.5e-4 1e-4)
printf '%-9s %-9s %8s %8s %8s %8s %9s %9s %8s\n' period completed p50_us p99_us p999_us max_us overruns bad_cycles cycles
for p in "${periods[@]}"; do
  "$bin" preset circle | python3 -c "
import json, sys
s = json.load(sys.stdin)
s['control_period'] = float('$p')
s['substep'] = min(s['substep'], float('$p'))
json.dump(s, sys.stdout)" > "$dir/s.json"
  "$bin" emulate --listen 127.0.0.1:0 --realtime --scenario "$dir/s.json" > "$dir/emu.out" 2> /dev/null &
  emu=$!
  for _ in $(seq 50); do grep -q listening "$dir/emu.out" 2> /dev/null && break; sleep 0.1; done
  addr=$(sed -n 's/^listening on //p' "$dir/emu.out")
  "$bin" run --stage "udp://$addr" --scenario "$dir/s.json" --max-overruns 1000 --json \
    > "$dir/run.json" 2> /dev/null || true
  kill "$emu" 2> /dev/null || true
  wait "$emu" 2> /dev/null || true
  python3 - "$p" "$dir/run.json" <<'PY'
import json, sys
p, f = sys.argv[1], sys.argv[2]
try:
    r = json.load(open(f))
except Exception as e:
    print(f"{float(p)*1e3:<7.3g}ms  no summary ({e})")
    sys.exit(0)
j, l = r["jitter"], r.get("link") or {}
print(f"{float(p)*1e3:<7.3g}ms {str(r['completed']):<9} {j['median_us']:8.1f} {j['p99_us']:8.1f} "
      f"{j['p999_us']:8.1f} {j['worst_us']:8.1f} {j['overruns']:9d} {l.get('bad', 0):9d} {r['cycles']:8d}")
PY
done
