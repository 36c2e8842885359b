# The cheetah's cells of table1.yaml: the same runs (same configs, so the same hashes).
# Runs go seed by seed, so a bench cut short has every method on its first seeds; a
# run's two criteria share one fit (its target-return twin costs its scoring alone).
#   morphtransfer bench benchmarks/table1-halfcheetah.yaml --workers 2 --out results/bench/table1
name: table1-halfcheetah
pairs: [halfcheetah-3leg]
methods: [dcc, cyclegan, ecc, random, handmade, ecc-nosym, ecc-prior]
seeds: 0-4
criteria: [unpaired, target-return]
method_set:
  ecc-prior: [train.effect_loss=l1]
# The cheetah's runs keep the settings they were made with: every state entry learned (its config
# now shares the torso's).
pair_set: {halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]}
