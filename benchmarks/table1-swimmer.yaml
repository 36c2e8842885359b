# The swimmer's cells of table1.yaml with reward-free selection: the same runs (same
# configs, so the same hashes), made first because they are the cheapest pair.
#   morphtransfer bench benchmarks/table1-swimmer.yaml --workers 2 --out results/bench/table1
name: table1-swimmer
pairs: [swimmer-4link]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random, handmade]
seeds: 0-4
criteria: [unpaired]
method_set:
  ecc-prior: [train.effect_loss=l1]
