# Table I's two manipulation rows: every method on the robot-arm reaching pairs, 5 seeds,
# 10 evaluation episodes each (success rate in each cell), reward-free selection.
# Data: each arm pair's YAML (100 random episodes a robot a seed; the paper used 1000).
#   morphtransfer bench benchmarks/arms.yaml --workers 2
name: arms
pairs: [jaco-kinova3, ur5e-panda]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, random]
seeds: 0-4
criteria: [unpaired]
method_set:
  ecc-prior: [train.effect_loss=l1]   # the public code's recipe (--preset public-code)
