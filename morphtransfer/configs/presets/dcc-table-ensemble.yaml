# The README's main job, a transfer in minutes on 2 CPU cores: three fits of dcc-table-minutes
# (DCC's state map against the pair's joint table, which stays the action maps; 100 random
# episodes a robot, 7000 state-map steps) as one batched fit, each member with its own data,
# initialisation and sampling, acting as one: the coordinate-wise median of the three G(y).
# No target reward is read; the maps are used as they end. Run seed S has the members of
# seeds 3S, 3S+1, 3S+2. On halfcheetah-3leg, seeds 0-4: 1351.5 +- 528.1 (12-34% of the
# oracle a seed; seed 0 2351.5), where the 15 members alone average 1159.5 +- 648.3
# (results/dcc-minutes/). 4 min 50 s for one seed on the idle 2-core VM.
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
  criterion: last
eval:
  episodes: 5
ensemble:
  members: 3
  combine: median
