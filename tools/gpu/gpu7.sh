#!/bin/bash
# GPU: issue 9's candidate default (gc + asymmetry) in the 3D dam break to t = 1 s at l0 = 0.01,
# 0.0075 and 0.005 m beside today's default (containment corrections, front, residual, cost)
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
GA="--set numerics.gradient_correction=True --set numerics.free_surface=asymmetry"
run() { tag=$1; shift; echo "=== $tag"; timeout 100 python3 -m mpmps_warp scenarios/dambreak.py --device cuda:0 --quiet --failure-checkpoint none --series $OUT/$tag.csv "$@" 2>&1 | grep -E "error|simulated|wall time|throughput|PPE iter|guard|containment|energy at|front" ; }
{
run default_l0.01
run gc_asym_l0.01 $GA
run default_l0.0075 --set numerics.l0=0.0075
run gc_asym_l0.0075 --set numerics.l0=0.0075 $GA
run gc_asym_l0.005 --set numerics.l0=0.005 $GA
} 2>&1 | tee $OUT/dambreak3d_gc_asym.log
