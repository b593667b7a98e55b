#!/bin/bash
# GPU: SPHERIC test 2 in 3D at l0 = 0.01 m (1.17e6 particles), 4 s of the experiment, with the
# fastest measured PPE (multigrid_additive, float32 matrix); series of H1-H4 and P1-P8
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
T=${T_END:-3.0}
timeout ${LIMIT:-480} python3 -m mpmps_warp scenarios/spheric_test2.py --dim 3 --param l0=0.01 --param t_end=$T \
    --device cuda:0 --failure-checkpoint none --log-every 100000 \
    --set numerics.ppe_preconditioner=multigrid_additive --set numerics.ppe_matrix_precision=float32 \
    --series $OUT/spheric2_3d_l0_0.01.csv 2>&1 | grep -v Warning | tr '\r' '\n' | grep -v "^ *step " | tail -25 | tee $OUT/spheric2.log
