#!/bin/bash
# GPU (session after stop 27): where the 3D still-water currents are (tools/gpu/currents.py), at
# t = 3 s, with the four settings and with the correction alone.
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name --format=csv > $OUT/currents_3d.txt
timeout 150 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.gradient_correction=True numerics.collision_distance=0.8 \
  "numerics.surface_pressure='hydrostatic'" numerics.compressibility=1e-8 2>&1 | grep -v Warn | tee -a $OUT/currents_3d.txt
timeout 100 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.gradient_correction=True 2>&1 | grep -v Warn | tee -a $OUT/currents_3d.txt
