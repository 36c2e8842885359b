"""Training source policies with Stable-Baselines3: checkpoints, resume, evaluation.

``train_source`` is what ``morphtransfer train-source <env-id>`` runs. A run folder
holds ``checkpoint.zip`` + ``replay_buffer.pkl`` (written every
``checkpoint_every`` steps, atomically), ``policy.zip`` (the final model) and
``results.json`` (the final evaluation). Running it again on the same folder resumes
from the checkpoint, replay buffer included.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections import deque
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from tqdm.auto import tqdm

import morphtransfer_envs  # noqa: F401  (registers the MorphTransfer/* IDs)
from morphtransfer.config import OFF_POLICY_ALGORITHMS, SourceConfig, to_dict
from morphtransfer.data import machine
from morphtransfer.evaluation import evaluate_in_env

ALGORITHMS: dict[str, type[BaseAlgorithm]] = {"td3": TD3, "sac": SAC, "ppo": PPO}
OFF_POLICY = set(OFF_POLICY_ALGORITHMS)

CHECKPOINT = "checkpoint.zip"
REPLAY_BUFFER = "replay_buffer.pkl"
FINAL_POLICY = "policy.zip"
RESULTS = "results.json"
DEMONSTRATIONS = "demonstrations.json"
#: First episode seed of the demonstrations: apart from training, evaluation (10_000) and probe seeds.
DEMONSTRATION_SEED = 50_000


class DropCoordinates(BaseFeaturesExtractor):
    """Feature extractor that hides ``obs[0:2]``, the agent's absolute coordinates.

    The paper keeps the coordinates in the observation (to measure alignment), but a
    running robot's x grows without bound, which only hurts a value function. The
    policy still takes the full observation, so it acts unchanged in the
    ``MorphTransfer/*`` envs and behind ``CrossDomainTransferWrapper``.
    """

    def __init__(self, observation_space: gym.spaces.Box, n_coordinates: int = 2):
        super().__init__(observation_space, features_dim=int(observation_space.shape[0]) - n_coordinates)
        self.n_coordinates = n_coordinates

    def forward(self, observations: th.Tensor) -> th.Tensor:
        return observations[:, self.n_coordinates :]


def library_versions() -> dict[str, str]:
    """Versions of the libraries a result depends on."""
    import stable_baselines3

    from morphtransfer.data import library_versions as core_versions

    return {"python": platform.python_version(), **core_versions(), "stable_baselines3": stable_baselines3.__version__}


class ProgressBar(BaseCallback):
    """A tqdm bar over environment steps showing the mean of the recent episode returns."""

    def __init__(self, total: int, initial: int = 0, window: int = 10):
        super().__init__()
        self._bar = tqdm(total=total, initial=initial, desc="train-source", unit="step", dynamic_ncols=True)
        self._returns: deque[float] = deque(maxlen=window)

    def _on_step(self) -> bool:
        self._bar.update(self.training_env.num_envs)
        for info in self.locals.get("infos", []):
            if "episode" in info:  # added by SB3's Monitor at episode ends
                self._returns.append(float(info["episode"]["r"]))
                self._bar.set_postfix(recent_return=f"{np.mean(self._returns):.1f}")
        return True

    def _on_training_end(self) -> None:
        self._bar.close()


class Checkpointer(BaseCallback):
    """Saves model and replay buffer every ``every`` steps, never leaving a torn file."""

    def __init__(self, run_dir: Path, every: int, wall_before: float = 0.0):
        super().__init__()
        self.run_dir, self.every, self.wall_before = run_dir, every, wall_before
        self.start = time.time()
        self.next_at = 0

    def _on_training_start(self) -> None:
        self.next_at = (self.num_timesteps // self.every + 1) * self.every if self.every > 0 else -1

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        # At a rollout's end the last transition is in the buffer (not yet in _on_step).
        if self.every > 0 and self.num_timesteps >= self.next_at:
            save_checkpoint(self.model, self.run_dir)
            seconds = self.wall_before + time.time() - self.start
            (self.run_dir / "wall_time.json").write_text(json.dumps({"seconds": seconds, "steps": self.num_timesteps}))
            self.next_at += self.every


def save_checkpoint(model: BaseAlgorithm, run_dir: Path) -> None:
    """Write ``checkpoint.zip`` (+ replay buffer) atomically: a crash mid-write keeps the last."""
    tmp = run_dir / ("tmp_" + CHECKPOINT)
    model.save(tmp)
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        tmp_buffer = run_dir / ("tmp_" + REPLAY_BUFFER)
        model.save_replay_buffer(tmp_buffer)
        os.replace(tmp_buffer, run_dir / REPLAY_BUFFER)
    os.replace(tmp, run_dir / CHECKPOINT)


def build_model(config: SourceConfig, env: gym.Env) -> BaseAlgorithm:
    """A fresh SB3 model as the config describes."""
    algo = config.algo.lower()
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {config.algo!r}; known: {sorted(ALGORITHMS)}")
    hyper = dict(config.hyperparams)
    policy_kwargs = dict(hyper.pop("policy_kwargs", {}) or {})
    if config.drop_coordinates:
        if int(np.prod(env.observation_space.shape)) <= 2:
            raise ValueError(f"{config.env_id}: drop_coordinates hides obs[0:2], which would leave nothing of its "
                             f"{env.observation_space.shape} observation; set drop_coordinates: false")
        policy_kwargs["features_extractor_class"] = DropCoordinates
        if algo in OFF_POLICY:
            policy_kwargs.setdefault("share_features_extractor", False)
    if algo in OFF_POLICY and config.action_noise_std > 0 and algo == "td3":
        n = env.action_space.shape[0]
        hyper["action_noise"] = NormalActionNoise(np.zeros(n), config.action_noise_std * np.ones(n))
    return ALGORITHMS[algo]("MlpPolicy", env, seed=config.seed, policy_kwargs=policy_kwargs, verbose=0, **hyper)


def _expert(env: gym.Env):
    expert = getattr(env.unwrapped, "expert_action", None)
    if not callable(expert):
        raise ValueError(f"{env.spec.id if env.spec else env}: demonstrations need an env with a scripted expert "
                         "(an expert_action() method); this one has none")
    return expert


def run_episodes(model: BaseAlgorithm, env: gym.Env, episodes: int, seed: int, noise_std: float = 0.0,
                 student: bool = False) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """Run episodes of the env's scripted expert (or of ``model``, ``student=True``) into the replay buffer.

    The expert is ``env.unwrapped.expert_action()``: an action from the simulator's state
    (not the observation). Gaussian noise of std ``noise_std`` goes on each executed
    action, clipped to the action box, and the executed action is what is stored, so every
    transition is one the env really made. Episode ``i`` is seeded ``seed + i``.

    Returns the episodes' returns, lengths and successes; every visited observation; and
    the expert's noise-free action there, scaled to [-1, 1] as the policy outputs it (the
    labels of imitation).
    """
    expert = _expert(env)
    buffer = model.replay_buffer
    if buffer is None:
        raise ValueError("demonstrations go into a replay buffer: this algorithm has none")
    rng = np.random.default_rng(seed)
    low, high = env.action_space.low, env.action_space.high
    returns, lengths, successes, states, labels = [], [], [], [], []
    for i in range(episodes):
        obs, info = env.reset(seed=seed + i)
        total, steps, done = 0.0, 0, False
        while not done:
            label = np.clip(np.asarray(expert(), dtype=np.float32), low, high)
            states.append(obs)
            labels.append(model.policy.scale_action(label))
            action = model.predict(obs, deterministic=True)[0] if student else label
            action = np.clip(action + noise_std * rng.standard_normal(action.shape), low, high).astype(np.float32)
            next_obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            # SB3's buffer bootstraps through time-limit ends: it reads this key where done is set
            buffer.add(obs[None], next_obs[None], model.policy.scale_action(action)[None], np.array([reward]),
                       np.array([done]), [{"TimeLimit.truncated": truncated and not terminated}])
            obs, total, steps = next_obs, total + float(reward), steps + 1
        returns.append(total)
        lengths.append(steps)
        successes.append(bool(info.get("is_success", False)))
    summary = {"episodes": episodes, "seeds": [seed, seed + episodes - 1], "noise_std": noise_std,
               "returns": returns, "episode_lengths": lengths, "successes": successes, "transitions": int(sum(lengths))}
    return summary, np.asarray(states, dtype=np.float32), np.asarray(labels, dtype=np.float32)


def add_demonstrations(model: BaseAlgorithm, env: gym.Env, episodes: int, noise_std: float, seed: int) -> dict[str, Any]:
    """Put ``episodes`` episodes of ``env``'s scripted expert into ``model``'s replay buffer (see :func:`run_episodes`)."""
    return run_episodes(model, env, episodes, seed, noise_std)[0]


def fit_actor(model: BaseAlgorithm, states: np.ndarray, labels: np.ndarray, steps: int, batch_size: int = 256,
              lr: float = 1e-3, seed: int = 0) -> float:
    """Regress ``model``'s deterministic actor onto ``labels`` (actions in [-1, 1]); returns the last batch's MSE.

    The target actor is set to the result, so TD3 training that follows starts from it.
    """
    actor = model.actor
    optimizer = th.optim.Adam(actor.parameters(), lr=lr)
    obs, target = th.as_tensor(states, device=model.device), th.as_tensor(labels, device=model.device)
    generator = th.Generator().manual_seed(seed)
    loss = th.zeros(())
    actor.set_training_mode(True)
    for _ in range(steps):
        batch = th.randint(len(obs), (min(batch_size, len(obs)),), generator=generator)
        loss = th.nn.functional.mse_loss(actor(obs[batch]), target[batch])
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    actor.set_training_mode(False)
    model.actor_target.load_state_dict(actor.state_dict())
    return float(loss.detach())


def imitate(model: BaseAlgorithm, env: gym.Env, config: SourceConfig, seed: int) -> dict[str, Any]:
    """DAgger (Ross et al. 2011) on the env's scripted expert, before any RL step.

    Round 1 fits the actor to the expert's own episodes (``config.demonstrations`` of
    them, with the exploration noise); each later round runs the actor itself for as many
    episodes, labels every state it visits with the expert's action there, and refits on
    all labels so far. Every transition goes into the replay buffer. Returns each round's
    episodes (whose were they, returns, successes) and final loss.
    """
    states, labels, rounds = [], [], []
    for r in range(config.imitation_rounds):
        summary, s, a = run_episodes(model, env, config.demonstrations, seed + r * config.demonstrations,
                                     noise_std=config.action_noise_std if r == 0 else 0.0, student=r > 0)
        states.append(s)
        labels.append(a)
        loss = fit_actor(model, np.concatenate(states), np.concatenate(labels), config.imitation_steps, seed=config.seed + r)
        rounds.append({"round": r + 1, "episodes_of": "student" if r else "expert", **summary, "labels": int(sum(map(len, states))),
                       "loss": loss})
        tqdm.write(f"imitation round {r + 1}/{config.imitation_rounds}: {'student' if r else 'expert'} episodes "
                   f"{sum(summary['successes'])}/{config.demonstrations} successes, return {np.mean(summary['returns']):.1f}; "
                   f"actor MSE {loss:.4f} on {rounds[-1]['labels']} labels")
    return {"rounds": rounds, "steps_per_round": config.imitation_steps}


def train_source(
    config: SourceConfig, run_dir: str | Path, progress: bool = True, callbacks: list[BaseCallback] | None = None
) -> dict[str, Any]:
    """Train (or resume) a source policy and evaluate it; returns the results dict.

    Args:
        config: what to train.
        run_dir: folder for checkpoints, the final ``policy.zip`` and ``results.json``.
            If it holds a checkpoint, training resumes from it (replay buffer included).
        progress: show a progress bar.
        callbacks: extra SB3 callbacks.
    """
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.json").write_text(json.dumps(to_dict(config), indent=2))
    env = gym.make(config.env_id)
    algo_cls = ALGORITHMS.get(config.algo.lower())
    checkpoint = run_dir / CHECKPOINT
    wall_before = 0.0
    if checkpoint.exists():
        if algo_cls is None:
            raise ValueError(f"unknown algorithm {config.algo!r}; known: {sorted(ALGORITHMS)}")
        model = algo_cls.load(checkpoint, env=env)
        if (run_dir / REPLAY_BUFFER).exists() and hasattr(model, "load_replay_buffer"):
            model.load_replay_buffer(run_dir / REPLAY_BUFFER)
        state = run_dir / "wall_time.json"
        wall_before = json.loads(state.read_text())["seconds"] if state.exists() else 0.0
        print(f"resuming {config.env_id} from {checkpoint} at step {model.num_timesteps}")
    else:
        model = build_model(config, env)
        # added once: a resumed run finds them in the saved buffer and the saved actor
        if config.demonstrations:
            before = time.time()
            if config.imitation_rounds:
                demos = imitate(model, env, config, seed=DEMONSTRATION_SEED)
            else:
                demos = add_demonstrations(model, env, config.demonstrations, config.action_noise_std, seed=DEMONSTRATION_SEED)
                print(f"{config.env_id}: {demos['transitions']} demonstration steps in the replay buffer "
                      f"({sum(demos['successes'])}/{config.demonstrations} expert episodes succeeded)")
            (run_dir / DEMONSTRATIONS).write_text(json.dumps(demos, indent=2))
            wall_before = time.time() - before  # counted as training time
            save_checkpoint(model, run_dir)
            (run_dir / "wall_time.json").write_text(json.dumps({"seconds": wall_before, "steps": 0}))
    done_steps = model.num_timesteps
    remaining = max(config.total_steps - done_steps, 0)
    start = time.time()
    all_callbacks: list[BaseCallback] = [Checkpointer(run_dir, config.checkpoint_every, wall_before), *(callbacks or [])]
    if progress and remaining:
        all_callbacks.append(ProgressBar(config.total_steps, initial=done_steps))
    if remaining:
        model.learn(total_timesteps=remaining, callback=all_callbacks, reset_num_timesteps=False)
        save_checkpoint(model, run_dir)
    wall = wall_before + time.time() - start
    (run_dir / "wall_time.json").write_text(json.dumps({"seconds": wall}))
    model.save(run_dir / FINAL_POLICY)
    eval_env = gym.make(config.env_id)
    evaluation = evaluate_in_env(eval_env, model, config.eval_episodes, config.eval_seed)
    eval_env.close()
    returns, lengths = evaluation["returns"], evaluation["episode_lengths"]
    results = {
        "env_id": config.env_id,
        "algo": config.algo,
        "steps": int(model.num_timesteps),
        "seed": config.seed,
        "eval_seeds": [config.eval_seed, config.eval_seed + config.eval_episodes - 1],
        "eval_episodes": config.eval_episodes,
        "return_mean": float(np.mean(returns)),
        "return_std": float(np.std(returns)),
        "returns": returns,
        "episode_lengths": lengths,
        **({"success_rate": evaluation["success_rate"]} if "success_rate" in evaluation else {}),
        **({"demonstrations": json.loads((run_dir / DEMONSTRATIONS).read_text())} if config.demonstrations else {}),
        "wall_time_s": round(wall, 1),
        "machine": machine(),
        "versions": library_versions(),
        "config": to_dict(config),
    }
    (run_dir / RESULTS).write_text(json.dumps(results, indent=2))
    env.close()
    return results
