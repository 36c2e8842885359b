# ant-5leg: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: ant-5leg
# dcc-table (DCC's state map, the table below kept as the action maps), with the torso's and
# the stock bodies' entries shared and leg 5 held, is this pair's best reward-free recipe
# measured at full scale: seeds 0-4, 1343.7 / 1544.4 / 1554.3 / 1477.5 / 1350.5, 1454.1 +- 91.3
# with the selection below (46-54% of the oracle, every seed past holding still's 992.4;
# results/README.md, "The ant's realism, over more episodes"), against 736.8 +- 73.8 for the public code's ECC recipe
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
# Nearest-state realism over 10 rollout episodes chooses the checkpoint. On this recipe's five seeds (one fit,
# every score recorded; results/README.md, "The ant's realism, over more episodes") its picks evaluate to 1343.7 /
# 1544.4 / 1554.3 / 1477.5 / 1350.5, 1454.1 +- 91.3, level with per-dim realism over 2 episodes (1478.8 +- 89.3) and the
# held-out cycle terms (1431.5 +- 105.2), and it ranks a seed's checkpoints best: Spearman -0.67 with the recorded
# 3-episode return (-0.57 and -0.48), -0.82 with the return of its own 10 episodes. It leaves out the torso's x and y
# (observation dims 0, 1), which drift with the distance travelled and which the source policy does not see.
selection:
  criterion: realism-nearest
  realism_episodes: 10
  realism_drop: [0, 1]
