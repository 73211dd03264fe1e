#!/usr/bin/env bash
# Fan a study's shards out with GNU parallel, then merge them.
#
#   scripts/cluster/study-parallel.sh STUDY SHARDS OUTDIR [PARALLEL OPTIONS…]
#
# Locally: one shard per job slot (parallel's default, one per core). On other hosts: pass
# parallel's own options, e.g. `--sshlogin 4/node1,4/node2 --transferfile STUDY --return
# OUTDIR/shard-{}.jsonl --cleanup` (xytune at the same path there, or XYTUNE=…). Each shard
# runs with one thread; an interrupted fan-out resumes where it stopped when run again (each
# shard's results file is resumed). Writes OUTDIR/shard-K.jsonl, OUTDIR/summary.txt and
# OUTDIR/summary.json. XYTUNE names the binary (default: target/release/xytune).
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 STUDY SHARDS OUTDIR [PARALLEL OPTIONS…]" >&2
  exit 2
fi
study=$1 shards=$2 out=$3
shift 3
xytune=${XYTUNE:-target/release/xytune}
command -v parallel >/dev/null || { echo "$0: GNU parallel is not installed (scripts/setup.sh installs it)" >&2; exit 2; }
[ -x "$xytune" ] || { echo "$0: no xytune binary at $xytune (cargo build --release -p xytune-rig, or set XYTUNE)" >&2; exit 2; }
case $shards in ''|*[!0-9]*|0) echo "$0: SHARDS must be a whole number ≥ 1, not '$shards'" >&2; exit 2;; esac
mkdir -p "$out"
seq 0 $((shards - 1)) | parallel --will-cite --halt now,fail=1 "$@" \
  "$xytune" study run "$study" --shard "{}/$shards" --jobs 1 --out "$out/shard-{}.jsonl"
files=()
for k in $(seq 0 $((shards - 1))); do files+=("$out/shard-$k.jsonl"); done
"$xytune" study merge "${files[@]}" > "$out/summary.txt"
"$xytune" study merge "${files[@]}" --json > "$out/summary.json"
echo "$0: $shards shards merged into $out/summary.txt and $out/summary.json" >&2
