# ant-5leg: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: ant-5leg
train:
  phase1_steps: 10000   # the public code's schedule for Ant
  phase2_steps: 10000
# Hand-made joint correspondence, used only by method ecc-prior: legs 1-4 copy
# themselves; the fifth leg (behind, on the right: where the source's leg 3 sits)
# copies leg 3.
action_prior:
  source_to_target: [0, 1, 2, 3, 4, 5, 6, 7, 6, 7]
  target_to_source: [0, 1, 2, 3, 4, 5, 6, 7]
# The realism score leaves out the torso's x and y (observation dims 0, 1), which drift with
# the distance travelled and which the source policy does not see.
selection:
  realism_drop: [0, 1]
