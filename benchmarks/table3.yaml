# The paper's Table III: the effect of dataset size (random-action trajectories per
# robot) on halfcheetah-3leg, ECC as the public code trains it, 5 seeds. 20k trajectories
# are 20M transitions per robot (~8.4 GB of float32 for both): the last rows need the memory.
#   morphtransfer bench benchmarks/table3.yaml --workers 2
name: table3
pairs: [halfcheetah-3leg]
methods: [ecc-prior]
seeds: 0-4
criteria: [unpaired, target-return]
set: [train.effect_loss=l1]
sweep:
  data.episodes: [1000, 2000, 5000, 10000, 20000]
# The cheetah's runs keep the settings they were made with: every state entry learned (its config
# now shares the torso's).
pair_set: {halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]}
