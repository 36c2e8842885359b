# Table I's layout on the synthetic known-answer pair (morphtransfer_envs.synthetic):
# every method, 5 seeds, the pair's own config (200 episodes per robot, 2 x (1000 + 1000)
# steps, 64-wide nets), both selection criteria. ~30 s a run on one core.
#   morphtransfer bench benchmarks/synthetic.yaml --out results/bench/synthetic
name: synthetic
pairs: [pointmass-linear]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random]
seeds: 0-4
criteria: [unpaired, target-return]
