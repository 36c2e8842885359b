# Every method on the synthetic pair, on tiny data, one seed, both selection criteria:
# the bench's test (tests/test_bench.py); seconds per run. Far too small to rank methods.
#   morphtransfer bench benchmarks/smoke.yaml
name: smoke
pairs: [pointmass-linear]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random]
seeds: [0]
criteria: [unpaired, target-return]
set:
  - data.episodes=40
  - inverse_dynamics.steps=300
  - train.iterations=1
  - train.phase1_steps=100
  - train.phase2_steps=100
  - train.log_every=50
  - train.select_every=50
  - selection.target_return_episodes=1
  - eval.episodes=3
