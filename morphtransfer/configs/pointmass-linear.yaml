# Synthetic pair with a known answer (morphtransfer_envs.synthetic): small and fast,
# used by the tests and as a sanity check that a method recovers a linear map.
# Only what differs from the defaults of morphtransfer.config.TransferConfig.
pair: pointmass-linear
data:
  episodes: 200          # x 50 steps = 10k transitions per domain
  workers: 1
  holdout_fraction: 0.1
nets:
  map_hidden: [64, 64]
  action_map_hidden: [64, 64]
  discriminator_hidden: [64, 64]
  inverse_hidden: [64, 64]
inverse_dynamics:
  steps: 2000
train:
  iterations: 2
  phase1_steps: 1000
  phase2_steps: 1000
  batch_size: 256
  lr_maps: 0.001
  log_every: 250
  select_every: 250
  effect_loss: kl        # the paper's Gaussian KL for every method: the committed synthetic results ran so
# The joint pairing for method ecc-prior: target motor 0 is source motor 1 and the
# other way round (the pair's true H* = S a[perm] with perm = [1, 0]). It states which
# motor drives which and, by copying, that each pushes the same way; it does not say
# by how much beyond the action boxes, and nothing about the state map.
action_prior:
  source_to_target: [1, 0]
  target_to_source: [1, 0]
