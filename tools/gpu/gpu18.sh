#!/bin/bash
# GPU, 2026-12-22 (session after stop 24, second part). One stage per call: bash tools/gpu/gpu18.sh STAGE
# scenarios/dambreak.py in 3D now uses wet walls with a wall collision distance of 0.9 l0 (issue 9);
# the summary line splits the containment corrections into walls and above the rim.
#  a) the CUDA tests, the whole of tests/test_gpu_paths.py (their 3D dam breaks now run on wet walls);
#     the 3D dam break at l0 = 0.0075 m, the scenario against the library defaults (wall_layer, 0.5 l0),
#     and the scenario at Courant 0.5
#  b) the scenario at l0 = 0.005 m with room for the spray (tank.headroom = 1.4 m)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
M="python3 -m mpmps_warp scenarios/dambreak.py --device cuda:0 --quiet --failure-checkpoint none"
OLD="--set numerics.wall_boundary=wall_layer --set numerics.wall_collision_distance=None"
run() {  # tag, args...
  local tag=$1; shift
  echo "=== dambreak 3d $tag: $*"
  timeout 280 $M "$@" --series $OUT/db3d_$tag.csv 2>&1 | grep -v Warning | tail -12 | tee $OUT/db3d_$tag.log
  gzip -f $OUT/db3d_$tag.csv
}
case "$1" in
a)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > $OUT/gpu.txt 2>&1
  timeout 260 python3 -m pytest -q -p no:cacheprovider tests/test_gpu_paths.py 2>&1 | tail -8 | tee $OUT/tests_cuda.log
  run 0.0075_scenario --set numerics.l0=0.0075
  run 0.0075_library_defaults --set numerics.l0=0.0075 $OLD
  run 0.0075_courant0.5 --set numerics.l0=0.0075 --set numerics.courant=0.5 ;;
b)
  run 0.005_scenario --set numerics.l0=0.005 --set tank.headroom=1.4
  run 0.01_courant0.5 --set numerics.courant=0.5 ;;
esac
