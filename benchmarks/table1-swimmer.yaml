# The swimmer's cells of table1.yaml: the same runs (same configs, so the same hashes),
# made first because they are the cheapest pair. A run's two criteria share one fit; the
# target-return twins of runs made before that (2026-12-17) need a fit of their own.
#   morphtransfer bench benchmarks/table1-swimmer.yaml --workers 2 --out results/bench/table1
name: table1-swimmer
pairs: [swimmer-4link]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random, handmade]
seeds: 0-4
criteria: [unpaired, target-return]
method_set:
  ecc-prior: [train.effect_loss=l1]
# The swimmer's runs keep the settings they were made with: every state entry learned, joint 3
# copying joint 1 (its config now shares the head, holds joint 3 in the fit and blends it after).
pair_set:
  swimmer-4link: ["shared_state.derive=none", "action_prior.source_to_target_signs=[]", "action_prior.held_blend=[]"]
