#!/bin/bash
# GPU, 2026-12-22 (session after stop 24, third part). One stage per call: bash tools/gpu/gpu19.sh STAGE
# wet_layer walls (the wall layer solved as wall_layer, never Dirichlet beside liquid) with a wall
# collision distance of 0.9 l0, set explicitly so that the runs do not depend on the defaults.
#  a) the CUDA tests, the whole of tests/test_gpu_paths.py; the 3D dam break at l0 = 0.0075 m with
#     wet_layer + 0.9 l0, and at Courant 0.5
#  b) the same at l0 = 0.005 m (tank.headroom = 1.4 m) and at l0 = 0.01 m, Courant 0.5
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
M="python3 -m mpmps_warp scenarios/dambreak.py --device cuda:0 --quiet --failure-checkpoint none"
WL="--set numerics.wall_boundary=wet_layer --set numerics.wall_collision_distance=0.9"
run() {  # tag, args...
  local tag=$1; shift
  echo "=== dambreak 3d $tag: $*"
  timeout 280 $M $WL "$@" --series $OUT/db3d_$tag.csv 2>&1 | grep -v Warning | tail -12 | tee $OUT/db3d_$tag.log
  gzip -f $OUT/db3d_$tag.csv
}
case "$1" in
a)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > $OUT/gpu.txt 2>&1
  timeout 260 python3 -m pytest -q -p no:cacheprovider tests/test_gpu_paths.py > $OUT/tests_cuda.txt 2>&1
  tail -8 $OUT/tests_cuda.txt
  run 0.0075_wet_layer --set numerics.l0=0.0075
  run 0.0075_wet_layer_courant0.5 --set numerics.l0=0.0075 --set numerics.courant=0.5 ;;
b)
  run 0.005_wet_layer --set numerics.l0=0.005 --set tank.headroom=1.4
  run 0.01_wet_layer_courant0.5 --set numerics.courant=0.5 ;;
esac
