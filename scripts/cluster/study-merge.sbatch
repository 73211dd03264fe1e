#!/usr/bin/env bash
#SBATCH --job-name=xytune-merge
# Merge the shards of a study once its job array is done (study-slurm.sh submits it with
# --dependency=afterok:ARRAY). Writes OUT/summary.txt and OUT/summary.json.
set -euo pipefail
: "${OUT:?OUT: the results directory}" "${SHARDS:?SHARDS: the number of shards}"
files=()
for k in $(seq 0 $((SHARDS - 1))); do files+=("$OUT/shard-$k.jsonl"); done
"${XYTUNE:-xytune}" study merge "${files[@]}" > "$OUT/summary.txt"
"${XYTUNE:-xytune}" study merge "${files[@]}" --json > "$OUT/summary.json"
