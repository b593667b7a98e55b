#!/bin/bash
# GPU (session after stop 27): ensembles over Courant 0.18-0.22 of the candidates for the
# defaults: Buchner P1 at l0 = 0.01 m (default, correction, correction + collision 0.8, + surface
# value) and the 3D dam break validation case (default, collision 0.8, correction + collision 0.8).
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
G=numerics.gradient_correction=True
C=numerics.collision_distance=0.8
S="numerics.surface_pressure='hydrostatic'"
timeout 420 python3 tools/gpu/buchner_ensemble.py --device cuda:0 --l0 0.01 --label default \
  --label "gc=$G" --label "gc_cd=$G;$C" --label "gc_cd_sp=$G;$C;$S" 2>&1 | grep -v Warn | tee $OUT/buchner_l0_0.01_ensembles.txt
for tag in default cd gc_cd; do
  case $tag in default) sets=();; cd) sets=(--set $C);; gc_cd) sets=(--set $G --set $C);; esac
  for c in 0.18 0.19 0.2 0.21 0.22; do
    echo "=== $tag C $c"
    timeout 40 python3 tools/validate.py dambreak-3d --device cuda:0 --no-save "${sets[@]}" --set numerics.courant=$c 2>&1 \
      | grep -E "front_mm_rms |height_mm_rms|containment |status"
  done
done 2>&1 | tee $OUT/db3d_ensembles.txt
nvidia-smi --query-gpu=name --format=csv >> $OUT/db3d_ensembles.txt
