#!/usr/bin/env bash
# Every checkpoint of a fit scored by every selection criterion: the data of the
# selection study over checkpoints (benchmarks/checkpoint_study.py reads it).
#   bash benchmarks/checkpoint_study.sh PAIR OUT [SEEDS...]      (default seeds 0 1 2 3 4)
# One fit per seed, --preset public-code, chosen by state realism (no target reward read),
# with the held-out score and the target return (3 episodes, read only into the report)
# recorded at each checkpoint beside it. Every seed fits on the first seed's dataset
# (data.seed offsets the run seed's dataset back to it; each seed keeps its own
# initialisation, sampling and held-out split), so the data is collected once. Each seed's
# folder: results.json (its "checkpoints" hold the scores), model.pt, config.json.
set -euo pipefail
pair=$1 out=$2
shift 2
seeds=(${@:-0 1 2 3 4})
first=${seeds[0]}
data="$out/$pair-seed$first/data"
for s in "${seeds[@]}"; do
  run="$out/$pair-seed$s"
  [ -f "$run/results.json" ] && continue
  mkdir -p "$run"
  [ "$s" != "$first" ] && [ -d "$data" ] && ln -sfn "$(realpath "$data")" "$run/data"
  OMP_NUM_THREADS=1 morphtransfer transfer "$pair" --preset public-code --seed "$s" --set train.threads=1 \
    --set "data.seed=$(( (first - s) * 1000003 ))" \
    --set selection.criterion=realism --set "selection.record=[unpaired,target-return]" --out "$run"
done
