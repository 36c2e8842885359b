# Issue 4 item 5: HalfCheetah TD3 for 100k steps, the policy's networks with the torso's (x, z).
env_id: MorphTransfer/HalfCheetah-v0
algo: td3
total_steps: 100000
seed: 0
checkpoint_every: 25000
eval_episodes: 10
eval_seed: 10000
drop_coordinates: false
action_noise_std: 0.1
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 100000
  learning_starts: 25000
  policy_kwargs:
    net_arch: [256, 256]
