# swimmer-4link: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: swimmer-4link
# dcc-table (DCC's state map, the table below kept as the action maps), with the head's
# entries shared, the new third joint held during the fit and blended from the other two
# after it, is this pair's best reward-free recipe measured at full scale, the checkpoint
# chosen by nearest-state realism: seeds 0-4, 253.8 / 295.5 / 274.4 / 291.4 / 267.6,
# 276.5 +- 15.4 (79% of the oracle 350.6; by the moment-matching realism 269.7 +- 20.7; with
# the joint held throughout 235.7 +- 15.6; results/README.md, "Which checkpoint, scored
# better"), against 42.7 +- 62.7 for the public code's ECC recipe
# (results/bench/table1/, which keeps the settings below as they were: every entry learned,
# joint 3 copying joint 1).
method: dcc-table
# Hand-made joint correspondence, used by the methods that need one (ecc-prior's warm start,
# dcc's first phase, dcc-table's action maps): joints 1 and 2 copy themselves and the new
# third joint is held at the centre of its range (sign 0) while the maps are fitted and
# their checkpoint chosen; the maps then drive it by the blend -0.5 a1 + 0.5 a2 (held_blend,
# dcc-table only). Of the 25 blends with weights -1 to 1 in steps of 0.5, state realism (no
# reward read) ranks that one first through the hand-made state map, which then keeps
# 302.4 +- 2.2, against 242.5 +- 0.9 held and 0.4 +- 5.5 copying joint 1 as the public code
# does (results/pairing/swimmer-4link-blend-search-handmade/, -handmade-tables.json).
# Choosing the checkpoint with the blend instead gives 239.6 +- 36.0. held_blend: [] keeps it
# held; source_to_target_signs: [] copies joint 1 again.
action_prior:
  source_to_target: [0, 1, 0]
  source_to_target_signs: [1, 1, 0]
  target_to_source: [0, 1]
  held_blend: [[-0.5, 0.5]]
# The head's six entries (position, angle and their velocities) read alike in both robots,
# read off the two envs before any data is collected; the joints are learned. A fit on
# datasets alone needs the lists: `morphtransfer pairing swimmer-4link` prints them.
shared_state:
  derive: root
# The checkpoint is the one ranked first by the sum of its ranks under two reward-free scores
# of 10 episodes of the transferred policy: state realism by nearest neighbours (leaving out
# the torso's x and y, observation dims 0, 1, which drift with the distance travelled and
# which the source policy does not see) and effect realism (the forward model's error on the
# translated transitions against its error on the source policy's own). Nearest-state
# realism alone ranked the swimmer's checkpoints weakly (Spearman -0.37 and -0.24 over two
# sets of five seeds), the rank sum -0.76 and -0.73 (results/README.md, "The rank sum").
selection:
  criterion: effect-realism+realism-nearest
  realism_episodes: 10
  realism_drop: [0, 1]
