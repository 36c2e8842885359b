# ECC on swimmer-4link. Values follow the paper and its public code (shared/reference-notes.md):
# 1000 random episodes a domain, batch 32, Adam 1e-4 (maps) / 1e-3 (discriminators),
# weights adversarial 10, state cycle 50, effect 50, 3 iterations x 2 phases x 7000 batches a phase, as the public code.
pair: swimmer-4link
method: ecc
seed: 0
data:
  episodes: 1000
  max_episode_steps: null
  seed: 0
  workers: 2
  holdout_fraction: 0.05
  std_floor: 0.001
nets:
  map_hidden: [256, 256]
  action_map_hidden: [256, 256]
  discriminator_hidden: [256, 256]
  inverse_hidden: [256, 256]
  min_std: 0.01
  max_std: 1.0
inverse_dynamics:
  # The reference trains 10 epochs at batch 32 (~300k steps on 1M transitions); on 2 CPU
  # cores we take 20k steps at batch 256 (~5M samples, ~5 epochs) with the same halvings.
  steps: 20000
  batch_size: 256
  lr: 0.001
  lr_halve_at: [0.3, 0.7]
train:
  iterations: 3
  phase1_steps: 7000
  phase2_steps: 7000
  batch_size: 32
  lr_maps: 0.0001
  lr_discriminators: 0.001
  adam_betas: [0.5, 0.999]
  adversarial_loss: lsgan
  weights: {adversarial: 10.0, state_cycle: 50.0, effect: 50.0}
  log_every: 500
  select_every: 1000
  phase2_state_lr_scale: 1.0
  threads: 0
selection:
  criterion: unpaired
  target_return_episodes: 3
eval:
  episodes: 10
  seed: 1000
  deterministic: true
# Hand-made joint correspondence, used only by method ecc-prior: the new last joint
# copies the first, as the public code does (copying its neighbour instead drives the
# swimmer backwards: -106 vs 5.7 over 3 episodes, benchmarks/handmade_maps.py).
action_prior:
  source_to_target: [0, 1, 0]
  target_to_source: [0, 1]
