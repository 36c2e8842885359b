# The README's main job, a transfer in minutes on 2 CPU cores: three fits of dcc-table-minutes
# (DCC's state map against the pair's joint table, which stays the action maps; 100 random
# episodes a robot, 7000 state-map steps) as one batched fit, each member with its own data,
# initialisation and sampling; then the source policy is run through each member in the
# target (2 episodes, no reward read) and the member whose translated states look most like
# the source policy's own (state realism) acts alone. Run seed S has the members of seeds
# 3S, 3S+1, 3S+2. On halfcheetah-3leg, with its config's torso entries shared, seeds 0-4:
# 4498.1 / 4768.7 / 4831.2 / 4767.8 / 3820.3, 4537.2 +- 376.5 (55-70% of the oracle a seed;
# results/pairing/). Learning every entry (the runs before 2026-12-22), seeds 0-9:
# 1494.9 +- 574.4 (11-38% a seed), where the median of the three gives 1264.5 and the 30
# members alone average 1109.0 (results/dcc-minutes/, results/ensembles/).
method: dcc-table
data:
  episodes: 100
  workers: 2
  holdout_fraction: 0.1
inverse_dynamics:
  steps: 1000
train:
  iterations: 1
  phase1_steps: 7000
  log_every: 1000
selection:
  criterion: last   # each member's last checkpoint; by realism instead, seeds 0-4 gave 1391.2 +- 364.8 against 1593.5 +- 698.3
eval:
  episodes: 5
ensemble:
  members: 3
  combine: median
  pick: realism
