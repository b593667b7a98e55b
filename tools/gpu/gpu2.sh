#!/bin/bash
# GPU: benchmark at 1e6 fluid particles, three preconditioners, float64 and mixed precision
# (float32 matrix), then the memory at 4e6 (issue 14 targets)
set -o pipefail
cd "$(dirname "$0")/../.."
export PYTHONPATH=$HOME/site:$PWD PYTHONUNBUFFERED=1
timeout 420 python3 tools/bench.py --device cuda:0 --particles 1e6 --steps 20 --warmup 8 --timed-steps 5 --preconditioner jacobi multigrid multigrid_additive --precision float64 mixed --json $OUT/bench_1e6.json 2>&1 | grep -v Warning | tee $OUT/bench_1e6.log | tail -40
timeout 120 python3 tools/bench.py --device cuda:0 --particles 4e6 --steps 5 --warmup 3 --timed-steps 2 --preconditioner multigrid_additive --precision mixed float64 --json $OUT/bench_4e6.json 2>&1 | grep -v Warning | tee $OUT/bench_4e6.log | tail -8
