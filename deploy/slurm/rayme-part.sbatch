#!/bin/bash
# One task of a Slurm job array: renders share K of N of an image's tiles, where K is the task's
# place in the array and N the array's size, into OUT_DIR/part-K-of-N.rpart.
#
#   sbatch --array=0-3 deploy/slurm/rayme-part.sbatch SCENE OUT_DIR [rayme render options...]
#
# Every task must get the same options (resolution, camera, AA, ...); `rayme merge` refuses
# parts of different renders. deploy/slurm/render-split submits this and the merge together.
#SBATCH --job-name=rayme-part
#SBATCH --cpus-per-task=2
#SBATCH --output=rayme-part-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SCENE OUT_DIR [rayme render options...]" >&2
  exit 2
fi
scene=$1
out_dir=$2
shift 2
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
n=${SLURM_ARRAY_TASK_COUNT:?this script must run as a job array (sbatch --array)}
# The node's allocation bounds the render: threads, memory (refused up front when the scene's
# estimate is larger), and the files a scene may refer to (its own folder, unless
# RAYME_ASSET_ROOT names another one at submission).
limits=()
if [ -n "${SLURM_CPUS_PER_TASK:-}" ]; then
  limits+=(--threads "$SLURM_CPUS_PER_TASK")
fi
if [ -n "${SLURM_MEM_PER_NODE:-}" ]; then
  limits+=(--max-memory "${SLURM_MEM_PER_NODE}M")
elif [ -n "${SLURM_MEM_PER_CPU:-}" ]; then
  limits+=(--max-memory "$((SLURM_MEM_PER_CPU * ${SLURM_CPUS_PER_TASK:-1}))M")
fi
export RAYME_ASSET_ROOT="${RAYME_ASSET_ROOT:-$(cd "$(dirname "$scene")" && pwd)}"
mkdir -p "$out_dir"
exec "${RAYME:-rayme}" render "$scene" --tiles "$k/$n" -o "$out_dir/part-$k-of-$n.rpart" --quiet "${limits[@]}" "$@"
