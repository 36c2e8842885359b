# jaco-kinova3: only what differs from the defaults of morphtransfer.config.TransferConfig
# (the paper's and its public code's values).
pair: jaco-kinova3
# 100 random episodes (20k steps) a robot a seed, a tenth of the paper's 1000: robosuite
# steps at ~50-60/s on one core here (25 physics substeps per step, each with a Python
# controller), so 5 seeds x 2 robots take ~1 core-hour at this size (the paper's: ~10).
data:
  episodes: 100
# Hand-made joint correspondence, used only by method ecc-prior. Both arms are 7-joint
# Kinova designs with the same chain, read off their MuJoCo models at the start pose
# (world joint axes; benchmarks/arm_kinematics.py): base yaw, shoulder pitch, arm roll,
# elbow, forearm roll, wrist pitch, wrist roll, then the gripper (open -1 / close +1 on
# both). Joint k drives joint k; the elbow (joint 4) turns about +y on the Kinova3 and
# about -y on the Jaco, so its copy is mirrored.
action_prior:
  source_to_target: [0, 1, 2, 3, 4, 5, 6, 7]
  source_to_target_signs: [1, 1, 1, -1, 1, 1, 1, 1]
  target_to_source: [0, 1, 2, 3, 4, 5, 6, 7]
  target_to_source_signs: [1, 1, 1, -1, 1, 1, 1, 1]
