# Source policy for MorphTransfer/ReachKinova3-v0 (the jaco-kinova3 target; an upper bound): imitation of the env's scripted reach (DAgger), no RL steps.
# TD3 alone (256-256, batch 256, lr 3e-4, 10k random start steps) did not learn it in 60k steps
# (0.3 +- 0.1, no success in 10), as on its sibling the Jaco (results/arms/README.md). The scripted
# reach (ReachEnv.expert_action: resolved-rate control from the grip site's Jacobian, which no
# policy sees) succeeds on every seed, so the policy network is fitted to it: round 1 on 20 of its
# episodes, rounds 2-6 on the network's own 20 episodes each, every visited state labelled with the
# expert's action (morphtransfer.sources.imitate). The result is an SB3 TD3 model like the others.
env_id: MorphTransfer/ReachKinova3-v0
algo: td3
total_steps: 0            # the imitation alone; a positive value would fine-tune it with TD3
seed: 0
checkpoint_every: 10000
eval_episodes: 10
eval_seed: 10000
drop_coordinates: false   # no unbounded coordinates here: obs[0:2] are joint cosines
action_noise_std: 0.1     # on the expert's actions in round 1
demonstrations: 20        # episodes a round
imitation_rounds: 6
imitation_steps: 2000
hyperparams:
  learning_rate: 0.0003
  batch_size: 256
  buffer_size: 100000
  learning_starts: 10000
  policy_kwargs:
    net_arch: [256, 256]
