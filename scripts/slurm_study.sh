#!/usr/bin/env bash
# A haulsim study as a Slurm job array: one array task per shard, then one merge job.
#
#   scripts/slurm_study.sh submit SCENARIO.toml OUT N [sbatch options...]
#       submits an array of N tasks (each runs `haulsim study --shard i/N`) and a merge job
#       that starts when all of them succeeded (--dependency=afterok). Results: OUT/study
#       (the same files, byte for byte, as one `haulsim study` run); shards in OUT/shards/i.
#   scripts/slurm_study.sh shard SCENARIO.toml OUT N      (inside an array task: i = SLURM_ARRAY_TASK_ID)
#   scripts/slurm_study.sh merge SCENARIO.toml OUT N      (inside the merge job)
#
# HAULSIM=/path/to/haulsim picks the binary (default: `haulsim` on the PATH). Threads per task:
# the task's CPUs (SLURM_CPUS_PER_TASK) unless RAYON_NUM_THREADS is set. See docs/cluster.md.
#SBATCH --job-name=haulsim-study
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
set -euo pipefail

usage() {
  sed -n '2,14p' "$0" >&2
  exit 2
}

[ $# -ge 4 ] || usage
mode=$1 scenario=$2 out=$3 n=$4
shift 4
haulsim=${HAULSIM:-haulsim}
case $n in '' | *[!0-9]* | 0) echo "slurm_study.sh: N must be a whole number >= 1, got '$n'" >&2; exit 2 ;; esac
[ -f "$scenario" ] || { echo "slurm_study.sh: no scenario file $scenario" >&2; exit 2; }

case $mode in
  submit)
    command -v sbatch >/dev/null || { echo "slurm_study.sh: sbatch not found (run on a Slurm login node)" >&2; exit 2; }
    mkdir -p "$out/logs"
    self=$(realpath "$0")
    array=$(sbatch --parsable --array="1-$n" --output="$out/logs/shard-%a.log" "$@" \
      "$self" shard "$scenario" "$out" "$n")
    array=${array%%;*}
    merge=$(sbatch --parsable --dependency="afterok:$array" --cpus-per-task=1 \
      --output="$out/logs/merge.log" "$@" "$self" merge "$scenario" "$out" "$n")
    echo "submitted the shards as job array $array (1-$n) and the merge as job ${merge%%;*}"
    echo "results: $out/study (when job ${merge%%;*} has finished)"
    ;;
  shard)
    i=${SLURM_ARRAY_TASK_ID:?"slurm_study.sh shard: SLURM_ARRAY_TASK_ID is not set (run it as an array task)"}
    export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
    mkdir -p "$out/shards"
    "$haulsim" study --config "$scenario" --shard "$i/$n" --out "$out/shards/$i"
    ;;
  merge)
    dirs=()
    for i in $(seq 1 "$n"); do dirs+=("$out/shards/$i"); done
    "$haulsim" merge "${dirs[@]}" --out "$out/study"
    ;;
  *) usage ;;
esac
