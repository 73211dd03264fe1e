#!/usr/bin/env bash
#SBATCH --job-name=xytune-study
#SBATCH --cpus-per-task=1
# One shard of a study, as task K of a Slurm job array of SHARDS tasks
# (sbatch --array=0-(SHARDS-1)); submitted by study-slurm.sh, which passes STUDY, OUT,
# SHARDS and XYTUNE in the environment. A task that is run again resumes its shard.
set -euo pipefail
: "${STUDY:?STUDY: the study file}" "${OUT:?OUT: the results directory}"
k=${SLURM_ARRAY_TASK_ID:?not a task of a job array}
n=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?SHARDS: the number of shards}}
exec "${XYTUNE:-xytune}" study run "$STUDY" --shard "$k/$n" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT/shard-$k.jsonl"
