#!/bin/bash
# GPU (session after stop 27): the 3D still-water currents at l0 = 0.02 m on the GPU, to compare
# with the same runs on the CPU (out of the 2D-calm / 3D-agitated question).
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name --format=csv > $OUT/currents_3d_l0_0.02.txt
timeout 80 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.l0=0.02 numerics.gradient_correction=True 2>&1 | grep -v Warn | tee -a $OUT/currents_3d_l0_0.02.txt
timeout 80 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.l0=0.02 numerics.gradient_correction=True numerics.collision_distance=0.8 \
  "numerics.surface_pressure='hydrostatic'" numerics.compressibility=1e-8 2>&1 | grep -v Warn | tee -a $OUT/currents_3d_l0_0.02.txt
