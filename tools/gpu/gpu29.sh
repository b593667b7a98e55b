#!/bin/bash
# GPU (session after stop 27): the four together, G + C + S + K (gradient correction, collision
# distance 0.8 l0, surface value, compressibility 1e-8 1/Pa): 3D still water 10 s over Courant
# 0.19-0.21, Buchner P1 at l0 = 0.01 m over Courant 0.18-0.22, the 3D dam break.
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
G=numerics.gradient_correction=True
C=numerics.collision_distance=0.8
S="numerics.surface_pressure='hydrostatic'"
K=numerics.compressibility=1e-8
for c in 0.2 0.19 0.21; do
  echo "=== hs3d G+C+S+K C $c"
  timeout 110 python3 tools/validate.py hydrostatic-10s-3d --device cuda:0 --no-save --set $G --set $C --set "$S" --set $K \
    --set numerics.courant=$c 2>&1 | grep -E "floor_|mean_speed|status|wall time"
done 2>&1 | tee $OUT/hs3d_gcsk.txt
timeout 150 python3 tools/gpu/buchner_ensemble.py --device cuda:0 --l0 0.01 --label "gc_cd_sp_k=$G;$C;$S;$K" 2>&1 \
  | grep -v Warn | tee $OUT/buchner_l0_0.01_gcsk.txt
for c in 0.18 0.2 0.22; do
  echo "=== db3d G+C+S+K C $c"
  timeout 40 python3 tools/validate.py dambreak-3d --device cuda:0 --no-save --set $G --set $C --set "$S" --set $K \
    --set numerics.courant=$c 2>&1 | grep -E "front_mm_rms |height_mm_rms|containment |status"
done 2>&1 | tee $OUT/db3d_gcsk.txt
nvidia-smi --query-gpu=name --format=csv >> $OUT/db3d_gcsk.txt
