#!/bin/bash
# Buchner P1 at l0 = 0.02 m with wet_layer walls and a wall collision distance of 0.9 l0, at
# Courant 0.18..0.22 (the scatter of a chaotic flow; Courant 0.2 is the validate.py run).
# From the repository root: bash results/pressure/wet_layer_2026-12-22/buchner_scatter.sh [COURANTS]
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
for c in ${@:-0.18 0.19 0.21 0.22}; do
  python tools/validate.py buchner --set numerics.wall_boundary=wet_layer --set numerics.wall_collision_distance=0.9 \
    --set numerics.courant=$c --out out/scatter_wl09_$c 2>&1 | grep -E "rise_T |plateau |peak |noise |zero_fraction" | tr -s ' ' | tr '\n' ' ' | sed "s/^/wet_layer 0.9 courant=$c: /"; echo
done
