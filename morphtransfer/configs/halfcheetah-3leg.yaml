# halfcheetah-3leg: only what differs from the defaults of morphtransfer.config.TransferConfig,
# which follow the paper and its public code (1000 random episodes a domain, batch 32,
# Adam 1e-4 / 1e-3, weights 10/50/50, 3 iterations x 2 phases x 7000 steps).
pair: halfcheetah-3leg
# dcc-table (DCC's state map, this table kept as the action maps) is this pair's best
# reward-free recipe measured at full scale, over seeds 0-4 (results/bench/, Table I):
# 2083.3 +- 785.7, against DCC's 1450.2 +- 913.0 and the public code's ECC recipe's
# 609.8 +- 652.5.
method: dcc-table
# Hand-made joint correspondence, used by the methods that need one (ecc-prior's warm
# start, dcc's first phase, dcc-table's action maps): the second back leg copies the
# back leg; the source's back and front legs copy the target's first back leg and its
# front leg.
action_prior:
  source_to_target: [0, 1, 2, 0, 1, 2, 3, 4, 5]
  target_to_source: [0, 1, 2, 6, 7, 8]
# The checkpoint is chosen by state realism, state by state (realism-nearest): the source
# policy is run through the maps in the target (2 episodes at each checkpoint, no reward read)
# and the maps whose translated states lie nearest the policy's own in the source are kept. It
# needs the policy (fit(policy=...); the CLI loads the shipped one). With the torso shared, at
# full scale, seeds 0-4 (results/README.md, "All five seeds at full scale"; one fit scoring
# every criterion and evaluating each one's pick): 6174.4 / 5160.7 / 4672.7 / 4934.8 / 5481.5,
# 5284.8 +- 518.2, against 5083.5 +- 327.9 for the moment-matching realism (`realism`), 4837.4
# +- 647.3 for the held-out cycle terms (unpaired) and 5368.1 +- 478.3 for the target-return
# oracle. Learning every entry, seeds 0-14 (results/bench/realism-selection/): realism 2724.1
# +- 1088.5, unpaired 2069.9 +- 808.4. --preset pick-of-three makes three fits and lets the one
# realism ranks first act: 3145.0 +- 990.4 over seeds 0-4 (results/pick-of-three/).
# The score leaves out the torso's x and y (observation dims 0, 1), which drift with the
# distance travelled and which the source policy does not see.
selection:
  criterion: realism-nearest
  realism_drop: [0, 1]
# The torso's entries (its coordinates, rootz, rooty and their velocities) read the same in
# both robots, so G and F copy them and learn only the legs. These are the entries that move
# with the root joints alone, as shared_state.derive: root reads them off the two envs and
# `morphtransfer pairing halfcheetah-3leg` prints them (a test keeps the two the same);
# given here, a fit on datasets alone takes them too. dcc-table-minutes, seeds 0-4:
# 3859.1 +- 670.9 with them shared, against 1746.4 +- 606.0 learning every entry
# (results/pairing/); full scale, seeds 0-4: 5083.5 +- 327.9 (74% of the oracle;
# results/pairing/halfcheetah-3leg-dcc-table-torso-shared-recorded-seeds0-4/), against
# 2724.1 +- 1088.5 over seeds 0-14 learning every entry.
shared_state:
  source: [0, 1, 2, 3, 10, 11, 12]
  target: [0, 1, 2, 3, 13, 14, 15]
