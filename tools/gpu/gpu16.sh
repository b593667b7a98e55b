#!/bin/bash
# GPU, 2026-12-22 (session after stop 22). One stage per call: bash tools/gpu/gpu16.sh STAGE
#  a) the CUDA tests after 787e62d / 499027b (captured step, mirror, reorder, wall collision);
#     Buchner P1 in 2D at l0 = 0.0025 m (issue 9: does the plateau converge? 0.005 m runs on the CPU)
#  b) the 3D static droplet at R = 8 l0 (issue 12: a third 3D resolution); the 3D air dam break
#     at l0 = 0.01 m as the scenario sets it (issue 11: never run at this resolution)
#  c) the 3D rising bubble, Hysing case 1, l0 = 1/40 (issue 12); the 3D droplet at R = 12 l0
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
I="python3 -m mpmps_warp.validation.interface"
case "$1" in
a)
  nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv > $OUT/gpu.txt 2>&1
  timeout 170 python3 -m pytest -q -p no:cacheprovider tests/test_gpu_paths.py \
      -k "mirror or cuda_graph_step or reorder or wall_collision" 2>&1 | tail -6 | tee $OUT/tests_cuda.log
  echo "=== buchner l0 = 0.0025"
  timeout 380 python3 tools/validate.py buchner --device cuda:0 --set numerics.l0=0.0025 --tag l0=0.0025 \
      --out $OUT/validation 2>&1 | grep -v Warning | tail -25 | tee $OUT/buchner_0.0025.log ;;
b)
  echo "=== laplace 3d R = 8 l0"
  timeout 200 $I laplace-3d-csf --device cuda:0 --set numerics.l0=0.03125 --t-end 2.0 \
      --tag l0=0.03125 --out $OUT/interface 2>&1 | grep -v Warning | tail -15 | tee $OUT/laplace3d_8.log
  echo "=== dambreak_air 3d l0 0.01 (the scenario: Courant 0.05, walls 0.9 l0 in 3D)"
  timeout 270 python3 -m mpmps_warp scenarios/dambreak_air.py --dim 3 --device cuda:0 --quiet \
      --failure-checkpoint none --series $OUT/dba3d_wcd.csv 2>&1 | grep -v Warning | tail -20 | tee $OUT/dba3d_wcd.log ;;
c)
  echo "=== rising bubble 3d case 1 l0 1/40"
  timeout 300 python3 -m mpmps_warp scenarios/rising_bubble.py --dim 3 --device cuda:0 --quiet \
      --param case=1 --param l0=0.025 --failure-checkpoint none \
      --series $OUT/bubble3d.csv 2>&1 | grep -v Warning | tail -20 | tee $OUT/bubble3d.log
  echo "=== laplace 3d R = 12 l0"
  timeout 250 $I laplace-3d-csf --device cuda:0 --set numerics.l0=0.020833333333333332 --t-end 2.0 \
      --tag l0=0.0208 --out $OUT/interface 2>&1 | grep -v Warning | tail -15 | tee $OUT/laplace3d_12.log ;;
esac
