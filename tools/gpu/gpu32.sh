#!/bin/bash
# GPU (session after stop 27): which of the settings agitates the 3D still water's top layers at
# l0 = 0.01 m: the correction with the surface value alone, with the collision 0.8 alone (t = 3 s).
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name --format=csv > $OUT/currents_3d_factors.txt
timeout 70 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.gradient_correction=True numerics.collision_distance=0.8 2>&1 | grep -v Warn | tee -a $OUT/currents_3d_factors.txt
timeout 50 python3 tools/gpu/currents.py 3 3 cuda:0 numerics.gradient_correction=True "numerics.surface_pressure='hydrostatic'" 2>&1 | grep -v Warn | tee -a $OUT/currents_3d_factors.txt
