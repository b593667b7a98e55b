#!/bin/bash
# GPU, 2026-12-22 (session after stop 24). One stage per call: bash tools/gpu/gpu17.sh STAGE
#  a) the CUDA tests, the whole of tests/test_gpu_paths.py (new: the compressible gas rows and the
#     balanced csf force, first CUDA run of both); the 3D dam break at l0 = 0.0075 m, default
#     against the candidate default wet_wall + 0.9 l0 (issue 9: containment at a finer l0)
#  b) the same pair at l0 = 0.005 m with room for the spray (tank.headroom = 1.4 m; the runs of
#     2026-12-15 stopped at 0.65-0.74 s on a droplet leaving the 0.7 m headroom)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
M="python3 -m mpmps_warp scenarios/dambreak.py --device cuda:0 --quiet --failure-checkpoint none"
CAND="--set numerics.wall_boundary=wet_wall --set numerics.wall_collision_distance=0.9"
case "$1" in
a)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > $OUT/gpu.txt 2>&1
  timeout 260 python3 -m pytest -q -p no:cacheprovider tests/test_gpu_paths.py 2>&1 | tail -8 | tee $OUT/tests_cuda.log
  for l0 in 0.0075; do
    echo "=== dambreak 3d l0 $l0 default"
    timeout 100 $M --set numerics.l0=$l0 --series $OUT/db3d_${l0}_default.csv 2>&1 | grep -v Warning | tail -12 | tee $OUT/db3d_${l0}_default.log
    echo "=== dambreak 3d l0 $l0 wet_wall + 0.9"
    timeout 100 $M --set numerics.l0=$l0 $CAND --series $OUT/db3d_${l0}_cand.csv 2>&1 | grep -v Warning | tail -12 | tee $OUT/db3d_${l0}_cand.log
  done ;;
b)
  for v in default cand; do
    [ $v = cand ] && X="$CAND" || X=""
    echo "=== dambreak 3d l0 0.005 headroom 1.4 $v"
    timeout 280 $M --set numerics.l0=0.005 --set tank.headroom=1.4 $X --series $OUT/db3d_0.005_$v.csv 2>&1 | grep -v Warning | tail -12 | tee $OUT/db3d_0.005_$v.log
  done ;;
esac
