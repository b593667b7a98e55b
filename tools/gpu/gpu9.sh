#!/bin/bash
# GPU: the new CUDA test (block-reduced diagnostics), the multigrid set-up's parts at 1e6, and
# the 1e6 benchmark of the fastest PPE again (after the diagnostics change)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
timeout 120 python3 -m pytest -q -x -p no:cacheprovider tests/test_gpu_paths.py tests/test_multigrid.py 2>&1 | tail -4 | tee $OUT/tests_cuda_2.log
timeout 120 python3 tools/bench_mg_setup.py --device cuda:0 --particles 1e6 --repeats 5 --json $OUT/mg_setup_1e6.json 2>&1 | grep -v Warning | tail -16
timeout 150 python3 tools/bench.py --device cuda:0 --particles 1e6 --steps 20 --warmup 8 --timed-steps 5 --preconditioner multigrid_additive --precision mixed --json $OUT/bench_1e6_after.json 2>&1 | grep -v Warning | tee $OUT/bench_1e6_after.log | tail -22
