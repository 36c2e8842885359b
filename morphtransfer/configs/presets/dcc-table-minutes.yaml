# A transfer in minutes on 2 CPU cores, the README's main job: DCC's state map learned
# against the pair's joint table, which stays the action maps (method dcc-table), on 100
# random episodes a robot, 7000 state-map steps; the maps as they end (no action maps to
# choose among; no target reward read). On halfcheetah-3leg, seeds 0-4: 1746.4 +- 606.0,
# 15-37% of the oracle a seed, against 1408.8 +- 336.8 for dcc-minutes, the same G with
# DCC's learned action maps; seeds 0-14 (the members of dcc-table-ensemble's five runs):
# 1159.5 +- 648.3 (results/dcc-minutes/).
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
