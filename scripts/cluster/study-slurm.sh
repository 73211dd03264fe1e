#!/usr/bin/env bash
# Run a study on a Slurm cluster: a job array of SHARDS tasks, one shard each
# (study-array.sbatch), and a merge job that runs when they have all succeeded
# (study-merge.sbatch).
#
#   scripts/cluster/study-slurm.sh [--wait] STUDY SHARDS OUTDIR [SBATCH OPTIONS…]
#
# OUTDIR must be on a file system the nodes share; XYTUNE names the binary the nodes run
# (default: this checkout's target/release/xytune). Prints the two job ids; with --wait,
# returns when the merge is done (its exit status). SBATCH OPTIONS go to both jobs
# (e.g. --partition=…, --time=…).
set -euo pipefail
wait=()
if [ "${1:-}" = --wait ]; then wait=(--wait); shift; fi
if [ $# -lt 3 ]; then
  echo "usage: $0 [--wait] STUDY SHARDS OUTDIR [SBATCH OPTIONS…]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
study=$(realpath "$1") shards=$2 out=$3
shift 3
case $shards in ''|*[!0-9]*|0) echo "$0: SHARDS must be a whole number ≥ 1, not '$shards'" >&2; exit 2;; esac
mkdir -p "$out"
out=$(realpath "$out")
xytune=$(realpath "${XYTUNE:-$here/../../target/release/xytune}")
env=ALL,STUDY=$study,OUT=$out,SHARDS=$shards,XYTUNE=$xytune
array=$(sbatch --parsable --array=0-$((shards - 1)) --export="$env" \
  --output="$out/slurm-%A_%a.out" "$@" "$here/study-array.sbatch")
array=${array%%;*}
echo "array job $array: $shards shards"
merge=$(sbatch --parsable "${wait[@]}" --dependency=afterok:"$array" --kill-on-invalid-dep=yes \
  --export="$env" --output="$out/slurm-merge-%j.out" "$@" "$here/study-merge.sbatch")
echo "merge job ${merge%%;*}: $out/summary.txt"
