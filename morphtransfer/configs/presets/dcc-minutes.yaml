# DCC (the official DCC code's recipe) in minutes on 2 CPU cores: 100 random episodes a
# robot and one iteration of 7000 state-map steps (the pair's joint table as the action
# maps) and 1000 action-map steps. On halfcheetah-3leg, seeds 0-4: 1408.8 +- 336.8, every
# seed 15-28% of the oracle (results/dcc-minutes/); keeping the table as the action maps
# instead (dcc-table-minutes, the README's main job) gives 1746.4 +- 606.0.
method: dcc
data:
  episodes: 100
  workers: 2
  holdout_fraction: 0.1
inverse_dynamics:
  steps: 1000
train:
  iterations: 1
  phase1_steps: 7000
  phase2_steps: 1000
  log_every: 1000
  select_every: 1000
selection:
  criterion: unpaired   # DCC's own held-out cycle terms choose the checkpoint
eval:
  episodes: 5
shared_state:   # every state entry learned, as the runs that made this preset (the cheetah's and the ant's configs share some)
  source: []
  target: []
  derive: none
