# TD3 source policy for MorphTransfer/ReachJaco-v0 (paper: 256-256 nets, batch 256, lr 3e-4).
# Reaching pays dense shaping and ends on success, so it learns in far fewer steps than
# locomotion; robosuite steps at ~50/s beside TD3's updates, so the budget is kept small.
# TD3 alone did not learn it in 90k steps (it hovered ~7 cm off the cube; results/arms/README.md),
# so 30 episodes of the env's scripted reach (expert_action) start in the replay buffer.
env_id: MorphTransfer/ReachJaco-v0
algo: td3
total_steps: 60000
seed: 0
checkpoint_every: 10000
eval_episodes: 10
eval_seed: 10000
drop_coordinates: false   # no unbounded coordinates here: obs[0:2] are joint cosines
action_noise_std: 0.1
demonstrations: 30        # ~1.6k expert steps, each with the exploration noise on its action
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 100000     # >= total_steps: nothing is ever dropped
  learning_starts: 5000    # random actions before learning; the demonstrations are there already
  policy_kwargs:
    net_arch: [256, 256]
