# ur5e-panda: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: ur5e-panda
# 100 random episodes (20k steps) a robot a seed, a tenth of the paper's 1000: robosuite
# steps at ~50-60/s on one core here (25 physics substeps per step, each with a Python
# controller), so 5 seeds x 2 robots take ~1 core-hour at this size (the paper's: ~10).
data:
  episodes: 100
# Hand-made joint correspondence, used only by method ecc-prior, read off the MuJoCo
# models at the start pose (world joint axes and the end effector's velocity per joint;
# benchmarks/arm_kinematics.py). UR5e (6 joints): shoulder pan (z), shoulder lift,
# elbow, wrist 1 (the three parallel pitch joints), wrist 2 (a horizontal axis), wrist 3
# (z, the tool roll). Panda (7 joints): 1 yaw (z), 2 shoulder pitch, 3 arm roll (z at
# this pose), 4 elbow pitch, 5 forearm roll (near z), 6 wrist pitch, 7 flange roll (z).
# Pan -> 1, lift -> 2, elbow -> 4, wrist 1 -> 6, wrist 3 -> 7, gripper -> gripper;
# Panda's elbow and wrist pitch turn about -y where the UR5e's turn about +y: mirrored.
# Panda's joints 3 and 5 and the UR5e's wrist 2 have no counterpart: sign 0 holds them
# at the box's centre, a zero joint velocity.
# `morphtransfer pairing ur5e-panda` derives this same table from the models (chain alignment).
action_prior:
  source_to_target: [0, 1, 0, 2, 0, 3, 5, 6]
  source_to_target_signs: [1, 1, 0, -1, 0, -1, 1, 1]
  target_to_source: [0, 1, 3, 5, 0, 6, 7]
  target_to_source_signs: [1, 1, -1, -1, 0, 1, 1]
