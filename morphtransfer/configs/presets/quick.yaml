# A few-minute version of any pair's config (2 CPU cores): the README's main job.
# Far too small to transfer well; it exercises the whole pipeline end to end.
data:
  episodes: 20
  workers: 2
  holdout_fraction: 0.1
inverse_dynamics:
  steps: 1000
train:
  iterations: 1
  phase1_steps: 800
  phase2_steps: 800
  log_every: 200
  select_every: 200
eval:
  episodes: 2
