# TD3 source policy for MorphTransfer/HalfCheetah-v0 (paper: 256-256 nets, batch 256, lr 3e-4).
env_id: MorphTransfer/HalfCheetah-v0
algo: td3
total_steps: 300000
seed: 0
checkpoint_every: 25000
eval_episodes: 10
eval_seed: 10000
drop_coordinates: true
action_noise_std: 0.1
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 300000    # = total_steps: nothing is ever dropped, a third of the memory
  learning_starts: 25000
  policy_kwargs:
    net_arch: [256, 256]
