#!/bin/bash
# GPU, next lease: what stop 20 left. Run after the install (call 8 of the wz transfer).
# 1) the CUDA tests of the spray-gap gauge (never run on a GPU) and the headroom
# 2) the 3D dam break at l0 = 0.005 m with more headroom (it lost a spray droplet at 0.65-0.74 s)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
timeout 150 python3 -m pytest -q -x -p no:cacheprovider tests/test_probes.py tests/test_headroom.py tests/test_gpu_paths.py -k "gauge or headroom or graph or block" 2>&1 | tail -4 | tee $OUT/tests_cuda_3.log
for s in default wet_wall; do
  echo "=== l0 0.005 $s, headroom 2 m"
  extra=""; [ $s = wet_wall ] && extra="--set numerics.wall_boundary=wet_wall"
  timeout 150 python3 -m mpmps_warp scenarios/dambreak.py --device cuda:0 --quiet --failure-checkpoint none \
      --set numerics.l0=0.005 --set tank.headroom=2.0 $extra --series $OUT/db3d_0.005_$s.csv 2>&1 | grep -E "error|simulated|wall time|PPE iter|guard|energy at"
done 2>&1 | tee $OUT/dambreak3d_0.005_headroom.log
# 3) SPHERIC test 2 to 6 s (about 7 min): run it alone in the next call:
#    OUT=$OUT T_END=6.0 LIMIT=560 bash tools/gpu/gpu8.sh
