#!/usr/bin/env bash
# Every synthetic known-answer fit quoted in README.md / results/README.md, two at a time
# (one torch thread each), appended to results/synthetic/runs.jsonl (~7 min on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
out=results/synthetic/runs.jsonl
mkdir -p "$(dirname "$out")" && : > "$out"
run() { python benchmarks/synthetic_transfer.py --json "$out" "$@"; }
for seed in 0 1 2; do
  run --method ecc --seed "$seed" & run --method ecc-prior --seed "$seed" & wait
  run --method ecc-prior --preset fixed-state-maps --seed "$seed" & run --method ecc-nosym --seed "$seed" & wait
done
for seed in 0 1 2; do  # the public code's deterministic inverse models and L1 effect loss
  run --method ecc --set train.effect_loss=l1 --seed "$seed" & run --method ecc-prior --set train.effect_loss=l1 --seed "$seed" & wait
  run --method ecc-prior --preset fixed-state-maps --set train.effect_loss=l1 --seed "$seed"
done
for seed in 0 1; do  # the prior's direction wrong on one motor; no spring (dynamics blind to position)
  run --method ecc-prior --preset fixed-state-maps --action-scale -2 0.5 --seed "$seed" &
  run --method ecc-prior --preset fixed-state-maps --env spring=0 --seed "$seed" & wait
done
