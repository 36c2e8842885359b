# F and G learn only before the effect-only / joint phases (phase-2 learning rate x 0).
# With method ecc-prior this is what transferred on halfcheetah-3leg (results/README.md):
# morphtransfer transfer halfcheetah-3leg --method ecc-prior --preset fixed-state-maps
train:
  phase2_state_lr_scale: 0.0
  effect_loss: kl          # the paper's Gaussian KL, as the runs that made this preset
selection:
  criterion: unpaired     # the held-out cycle + effect terms, as those runs
shared_state:   # every state entry learned, as the runs that made this preset (the cheetah's and the ant's configs share some)
  source: []
  target: []
  derive: none
