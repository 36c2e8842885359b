#!/usr/bin/env bash
# The arm pairs' transfers with the current best recipe (ecc-prior, preset public-code):
# one random-action dataset a robot (data seed 0, the pair YAML's size), 5 seeds fitted
# together on it (each its own initialisation and sampling), each evaluated on 10
# episodes; the results and each seed's model (~3 MB) go to
# results/arms/<pair>-public-code-seeds0-4-shared-data/.
# (Per-seed datasets, as the locomotion pairs', would cost 5x the collection: robosuite
# steps at ~50/s a core here.)
#   bash benchmarks/arm_transfers.sh [pair ...]     (default: both pairs)
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=("$@")
[ ${#pairs[@]} -gt 0 ] || pairs=(jaco-kinova3 ur5e-panda)
for pair in "${pairs[@]}"; do
    name=$pair-public-code-seeds0-4-shared-data
    out=runs/arms/$name
    mkdir -p "$out"
    start=$(date +%s)
    morphtransfer collect "$pair" --out "$out/data"
    morphtransfer fit "$pair" --preset public-code --data "$out/data" --seeds 0-4 --out "$out/model.pt" | tee "$out/fit.log"
    for seed in 0 1 2 3 4; do
        extra=(); [ "$seed" -eq 0 ] || extra=(--no-baselines)
        morphtransfer evaluate "$pair" --model "$out/model-seed$seed.pt" --out "$out/seed$seed" "${extra[@]}"
    done
    dest=results/arms/$name
    mkdir -p "$dest"
    for seed in 0 1 2 3 4; do
        mkdir -p "$dest/seed$seed" && cp "$out/seed$seed"/{results.json,alignment.csv} "$dest/seed$seed/"
        cp "$out/model-seed$seed.pt" "$dest/seed$seed/model.pt"
    done
    cp "$out/fit.log" "$dest/"
    python3 benchmarks/summarize_arms.py "$dest" --pair "$pair" --seconds $(( $(date +%s) - start ))
done
