# Three fits of the pair's recipe as one batched fit, each member with its own data,
# initialisation and sampling (run seed S: members 3S, 3S+1, 3S+2); then the source policy is
# run through each member in the target (selection.realism_episodes, no reward read) and the
# member whose translated states look most like the policy's own in the source acts alone
# (ensemble.pick: realism). Three times the collection and the fit of one run.
#   morphtransfer transfer halfcheetah-3leg --preset pick-of-three --seed S
# On halfcheetah-3leg at full scale (its dcc-table recipe, each fit choosing its checkpoint by
# realism), over the five ensembles of seeds 0-14 fitted one at a time
# (results/bench/realism-selection/, benchmarks/checkpoint_study.py --groups 3):
# 4568.5 / 3233.4 / 1726.8 / 4194.4 / 3633.2, 3471.2 +- 985.2 (50% of the oracle), where
# the same fits alone give 2724.1 +- 1088.5. This preset end to end, seeds 0-4 (its members
# another draw of the same seeds, results/pick-of-three/): 4773.5 / 3340.9 / 1713.3 /
# 3157.5 / 2739.8, 3145.0 +- 990.4 (46%), 10-25 min of fit a seed here.
ensemble:
  members: 3
  pick: realism
