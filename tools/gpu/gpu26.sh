#!/bin/bash
# GPU (session after stop 27): the fluid pairs' collision distance 0.8 l0 against the default 0.5
# in the 3D dam break: Courant 0.46-0.54 survival to t = 1 s at l0 = 0.01 / 0.0075 / 0.005 m, and
# the validation case (front, residual height, containment) at the default Courant 0.2.
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name --format=csv > $OUT/gpu.txt
E=tools/gpu/courant_ensemble.py
CD="cd0.8=numerics.collision_distance=0.8"
timeout 200 python3 $E --dim 3 --l0 0.01 --label default --label $CD 2>&1 | grep -v Warn | tee $OUT/ens3d_l0_0.01.txt
v() {  # tag, overrides...
  local tag=$1; shift
  echo "=== $tag"
  timeout 60 python3 tools/validate.py dambreak-3d --device cuda:0 --tag $tag --no-save "$@" 2>&1 \
    | grep -E "containment|front_mm_rms |height_mm_rms|Z_at_T1 |status|steps" | tee $OUT/$tag.log
}
v db3d_default
v db3d_cd08 --set numerics.collision_distance=0.8
timeout 150 python3 $E --dim 3 --l0 0.0075 --label default --label $CD 2>&1 | grep -v Warn | tee $OUT/ens3d_l0_0.0075.txt
timeout 130 python3 $E --dim 3 --l0 0.005 --courant 0.46,0.5,0.54 --label default --label $CD 2>&1 | grep -v Warn | tee $OUT/ens3d_l0_0.005.txt
