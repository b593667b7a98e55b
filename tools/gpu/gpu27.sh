#!/bin/bash
# GPU (session after stop 27): the collision distance 0.8 l0 (C) with the gradient correction (G)
# and the surface value (S): 3D still water for 10 s, the 3D dam break (validation case and
# containment to t = 1 s), Buchner P1 at l0 = 0.01 and 0.005 m.
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name --format=csv > $OUT/gpu.txt
G=numerics.gradient_correction=True
S="numerics.surface_pressure='hydrostatic'"
C=numerics.collision_distance=0.8
v() {  # tag, timeout, case, overrides...
  local tag=$1 t=$2 case=$3; shift 3
  echo "=== $tag"
  timeout $t python3 tools/validate.py $case --device cuda:0 --tag $tag --no-save "$@" 2>&1 \
    | grep -v Warning | grep -E "floor_|mean_speed|rise_T|plateau_rel|peak_rel|noise|zero_frac|containment|Z_at_T1 |front_mm_rms |height_mm_rms|status|steps|wall time" \
    | tee $OUT/$tag.log
}
cli() {  # tag, overrides...
  local tag=$1; shift
  echo "=== $tag"
  timeout 60 python3 -m mpmps_warp scenarios/dambreak.py --dim 3 --device cuda:0 --t-end 1 --quiet "$@" 2>&1 \
    | grep -E "simulated|guard rails|error" | tee $OUT/$tag.log
}
v db3d_gc_c 60 dambreak-3d --set $G --set $C
v db3d_gc_c_s 60 dambreak-3d --set $G --set $C --set "$S"
cli db3d_1s_gc_c --set $G --set $C
cli db3d_1s_c_c05 --set $C --set numerics.courant=0.5
v hs3d_gc_c 120 hydrostatic-10s-3d --set $G --set $C
v hs3d_gc_c_s 120 hydrostatic-10s-3d --set $G --set $C --set "$S"
v b001_c 90 buchner --set numerics.l0=0.01 --set $C
v b001_gc_c_s 90 buchner --set numerics.l0=0.01 --set $G --set $C --set "$S"
v b0005_c 90 buchner --set numerics.l0=0.005 --set $C
v b0005_gc_c 90 buchner --set numerics.l0=0.005 --set $G --set $C
