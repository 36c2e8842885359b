#!/usr/bin/env bash
# The arm pairs' transfers with the current best recipe (ecc-prior, preset public-code),
# 5 seeds in one batched fit per pair; small result files are copied to results/arms/.
#   bash benchmarks/arm_transfers.sh [pair ...]     (default: both pairs)
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=("$@")
[ ${#pairs[@]} -gt 0 ] || pairs=(jaco-kinova3 ur5e-panda)
for pair in "${pairs[@]}"; do
    out=runs/arms/$pair-public-code-seeds0-4
    /usr/bin/time -v morphtransfer transfer "$pair" --preset public-code --seeds 0-4 --out "$out" 2> "$out.time" | tee "$out.log"
    dest=results/arms/$pair-public-code-seeds0-4
    mkdir -p "$dest"
    cp "$out/results.json" "$dest/"
    for seed_dir in "$out"/seed*; do
        mkdir -p "$dest/$(basename "$seed_dir")"
        cp "$seed_dir"/{results.json,config.json,alignment.csv} "$dest/$(basename "$seed_dir")/"
    done
    grep -E "Elapsed|Maximum resident" "$out.time" > "$dest/time.txt" || true
done
