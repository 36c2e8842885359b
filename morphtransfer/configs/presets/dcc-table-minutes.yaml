# A transfer in minutes on 2 CPU cores, the README's main job: DCC's state map learned
# against the pair's joint table, which stays the action maps (method dcc-table), on 100
# random episodes a robot, 7000 state-map steps; the maps as they end (no action maps to
# choose among; no target reward read). On halfcheetah-3leg, seeds 0-4, with its config's
# torso entries shared: 4498.1 / 4080.0 / 3048.8 / 4587.8 / 3080.8, 3859.1 +- 670.9, 44-66%
# of the oracle a seed (results/pairing/). Learning every entry instead (--set
# shared_state.source=[] --set shared_state.target=[], the runs before 2026-12-22):
# 1746.4 +- 606.0, against 1408.8 +- 336.8 for dcc-minutes, the same G with DCC's learned
# action maps; seeds 0-14: 1159.5 +- 648.3 (results/dcc-minutes/).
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
