#!/bin/bash
# GPU, prepared 2026-12-22 (session after stop 25; NOT RUN: that session had no device time).
# One stage per call: bash tools/gpu/gpu20.sh STAGE
#  a) the CUDA tests (tests/test_gpu_paths.py: never run since the free-slip viscous kernel, the
#     csf force's corrective matrix and free_surface = "none"); still water under air in 3D at
#     the scenario's l0 = 0.01 m (free_surface "none"; with the gradient correction as well)
#  b) the 3D rising bubble, Hysing case 1, l0 = 1/40, the scenario's setting (four free-slip side
#     walls, Hu & Adams, gradient correction); the 3D air dam break at l0 = 0.01 m with the
#     gradient correction (issue 11's front, against its single-phase pair)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
run() {  # tag, scenario, args...
  local tag=$1 scen=$2; shift 2
  echo "=== $tag: $scen $*"
  timeout 280 python3 -m mpmps_warp scenarios/$scen.py --dim 3 --device cuda:0 --quiet \
    --failure-checkpoint none "$@" --series $OUT/$tag.csv 2>&1 | grep -v Warning | tail -12 \
    | tee $OUT/$tag.log
  gzip -f $OUT/$tag.csv
}
case "$1" in
a)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > $OUT/gpu.txt 2>&1
  timeout 260 python3 -m pytest -q -p no:cacheprovider tests/test_gpu_paths.py > $OUT/tests_cuda.txt 2>&1
  tail -8 $OUT/tests_cuda.txt
  run swa3d_none still_water_air
  run swa3d_none_gc still_water_air --set numerics.gradient_correction=True ;;
b)
  run bubble3d_case1 rising_bubble --param case=1 --param l0=0.025
  run dba3d_gc dambreak_air --set numerics.gradient_correction=True
  run db3d_single_gc dambreak --set numerics.gradient_correction=True ;;
esac
