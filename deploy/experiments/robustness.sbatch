#!/usr/bin/env bash
# The robustness study as a Slurm array job: one shard per array task, then a merge that waits
# for all of them (docs/results.md, "Studies on more than one machine"). Every node needs
# gustguard installed (the package) and OUT on a file system the nodes share.
#
#   jid=$(sbatch --parsable --array=1-16 --export=ALL,OUT=/shared/rob deploy/experiments/robustness.sbatch)
#   sbatch --dependency=afterok:$jid --export=ALL,OUT=/shared/rob,SHARDS=16,MERGE=1 \
#       deploy/experiments/robustness.sbatch
#
# OUT: the study's directory (shards in OUT/shard-I/); SHARDS: the array's size, for the merge
# (the array tasks read SLURM_ARRAY_TASK_COUNT); ARGS: more gustguard-sim arguments for every
# shard (e.g. "--study /shared/robustness.yaml --quick").
#SBATCH --job-name=gustguard-robustness
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=gustguard-robustness-%A_%a.log
set -euo pipefail
: "${OUT:?set OUT to the study directory, on a shared file system}"
read -r -a args <<< "${ARGS:-}"
if [ "${MERGE:-0}" = 1 ]; then
  : "${SHARDS:?set SHARDS to the size of the array}"
  dirs=()
  for i in $(seq 1 "$SHARDS"); do dirs+=("$OUT/shard-$i"); done
  exec gustguard-sim --merge "${dirs[@]}" --out "$OUT"
fi
: "${SLURM_ARRAY_TASK_ID:?submit with --array=1-N}"
exec gustguard-sim --suite robustness --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
  --workers "${SLURM_CPUS_PER_TASK:-1}" --no-figures --out "$OUT/shard-$SLURM_ARRAY_TASK_ID" "${args[@]}"
