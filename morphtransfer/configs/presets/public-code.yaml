# ECC as the public reference code trains it: the hand-made action prior's warm start
# (method ecc-prior, F and G keep learning afterwards) and deterministic inverse models
# with an L1 effect loss instead of the paper's Gaussian KL. The best transfers
# measured here (results/README.md):
# morphtransfer transfer halfcheetah-3leg --preset public-code
method: ecc-prior
train:
  effect_loss: l1
selection:
  criterion: unpaired   # the held-out cycle + effect terms, as the runs that made this preset
shared_state:   # every state entry learned, as the runs that made this preset (the cheetah's and the ant's configs share some)
  source: []
  target: []
  derive: none
