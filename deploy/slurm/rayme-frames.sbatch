#!/bin/bash
# One task of a Slurm job array splitting a shot list (or an animation) by frame: task K of N
# renders frames K, K+N, K+2N... of the cameras in CAMERAS (a JSON list, or a quoted glob of
# camera files) to OUTPUT (frame numbers replace %04d, or are appended as -NNNN).
#
#   sbatch --array=0-7 deploy/slurm/rayme-frames.sbatch SCENE CAMERAS 'frames/f%04d.png' [options...]
#SBATCH --job-name=rayme-frames
#SBATCH --cpus-per-task=2
#SBATCH --output=rayme-frames-%A_%a.log
set -euo pipefail
if [ $# -lt 3 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 SCENE CAMERAS OUTPUT [rayme render options...]" >&2
  exit 2
fi
scene=$1
cameras=$2
output=$3
shift 3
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
mkdir -p "$(dirname "$output")"
exec "${RAYME:-rayme}" render "$scene" --camera "$cameras" --frames "$k/$n" -o "$output" --quiet "${limits[@]}" "$@"
