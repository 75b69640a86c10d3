#!/bin/bash
# Merges the N parts in OUT_DIR into IMAGE (.png or .exr); submit it after the array:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID deploy/slurm/rayme-merge.sbatch OUT_DIR N IMAGE
#SBATCH --job-name=rayme-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=rayme-merge-%j.log
set -euo pipefail
if [ $# -ne 3 ]; then
  echo "usage: sbatch $0 OUT_DIR N IMAGE" >&2
  exit 2
fi
out_dir=$1
n=$2
parts=()
for ((k = 0; k < n; k++)); do
  parts+=("$out_dir/part-$k-of-$n.rpart")
done
exec "${RAYME:-rayme}" merge "${parts[@]}" -o "$3"
