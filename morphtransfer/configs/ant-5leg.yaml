# ant-5leg: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: ant-5leg
# dcc-table (DCC's state map, the table below kept as the action maps), with the torso's and
# the stock bodies' entries shared and leg 5 held, is this pair's best reward-free recipe
# measured at full scale: seeds 0-4, 1452.8 / 1544.4 / 1615.5 / 1408.9 / 1372.3, 1478.8 +- 89.3
# (47-56% of the oracle, every seed past holding still's 992.4; results/README.md, "The torso
# shared, read off the models"), against 736.8 +- 73.8 for the public code's ECC recipe
# (results/bench/table1/, which keeps the settings below as they were: every entry learned,
# leg 5 copying leg 3).
method: dcc-table
train:
  phase1_steps: 10000   # the public code's schedule for Ant
  phase2_steps: 10000
# Hand-made joint correspondence, used by the methods that need one (ecc-prior's warm start,
# dcc's first phase, dcc-table's action maps): legs 1-4 copy themselves; the fifth leg
# (behind, on the right, where the source's leg 3 sits) is held at the centre of its range
# (signs 0). Hand-made maps keep 1470.7 +- 90.7 that way, against 7.0 +- 81.7 with leg 5
# copying leg 3 (results/pairing/ant-5leg-handmade-tables.json); source_to_target_signs: []
# copies leg 3 again.
action_prior:
  source_to_target: [0, 1, 2, 3, 4, 5, 6, 7, 6, 7]
  source_to_target_signs: [1, 1, 1, 1, 1, 1, 1, 1, 0, 0]
  target_to_source: [0, 1, 2, 3, 4, 5, 6, 7]
# The entries both robots read alike, read off the two envs before any data is collected: the
# torso's (position, orientation, velocities: 13) and the contact forces of the torso and legs
# 1-4 (78), paired body by body; leg 5's 16 entries and the legs' joints are learned. A fit on
# datasets alone needs the lists: `morphtransfer pairing ant-5leg` prints them.
shared_state:
  derive: root+bodies
# State realism chooses the checkpoint: on this recipe's five seeds its picks evaluate to 1452.8 /
# 1544.4 / 1615.5 / 1408.9 / 1372.3, 1478.8 +- 89.3, against 1431.5 +- 105.2 for the held-out cycle
# terms (unpaired), and it ranks a seed's checkpoints better (Spearman -0.57 within a seed against
# -0.48; results/README.md, "The ant's checkpoints, every score evaluated"). It leaves out the torso's
# x and y (observation dims 0, 1), which drift with the distance travelled and which the source
# policy does not see.
selection:
  criterion: realism
  realism_drop: [0, 1]
