# swimmer-4link: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: swimmer-4link
# Hand-made joint correspondence, used only by method ecc-prior: the new last joint
# copies the first, as the public code does (copying its neighbour instead drives the
# swimmer backwards: -106 vs 5.7 over 3 episodes, benchmarks/handmade_maps.py).
action_prior:
  source_to_target: [0, 1, 0]
  target_to_source: [0, 1]
# The realism score leaves out the torso's x and y (observation dims 0, 1), which drift with
# the distance travelled and which the source policy does not see.
selection:
  realism_drop: [0, 1]
