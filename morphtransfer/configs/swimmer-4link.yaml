# swimmer-4link: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: swimmer-4link
# dcc-table (DCC's state map, the table below kept as the action maps), with the head's
# entries shared and the new third joint held, is this pair's best reward-free recipe
# measured at full scale, the checkpoint chosen by state realism: seeds 0-4, 239.6 / 253.3 /
# 221.4 / 250.4 / 214.0, 235.7 +- 15.6 (67% of the oracle 350.6; the held-out cycle terms
# choose 217.1 +- 20.3 from the same fits; results/README.md, "The swimmer's third joint
# held"), against
# 42.7 +- 62.7 for the public code's ECC recipe (results/bench/table1/, which keeps the
# settings below as they were: every entry learned, joint 3 copying joint 1).
method: dcc-table
# Hand-made joint correspondence, used by the methods that need one (ecc-prior's warm start,
# dcc's first phase, dcc-table's action maps): joints 1 and 2 copy themselves and the new
# third joint is held at the centre of its range (sign 0). Hand-made maps keep 242.5 +- 0.9
# that way, against 0.4 +- 5.5 with the third joint copying the first, as the public code
# does (results/pairing/swimmer-4link-handmade-tables.json); source_to_target_signs: []
# copies it again.
action_prior:
  source_to_target: [0, 1, 0]
  source_to_target_signs: [1, 1, 0]
  target_to_source: [0, 1]
# The head's six entries (position, angle and their velocities) read alike in both robots,
# read off the two envs before any data is collected; the joints are learned. A fit on
# datasets alone needs the lists: `morphtransfer pairing swimmer-4link` prints them.
shared_state:
  derive: root
# State realism chooses the checkpoint; it leaves out the torso's x and y (observation dims
# 0, 1), which drift with the distance travelled and which the source policy does not see.
selection:
  criterion: realism
  realism_drop: [0, 1]
