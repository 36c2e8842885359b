"""Throughput and memory of every stage, each against the limit it could reach.

    python benchmarks/perf.py                 # the full measurement (~15 min on 2 cores)
    python benchmarks/perf.py --short         # a quick pass over every table (a test runs it)
    python benchmarks/perf.py --json benchmarks/perf.json

Side by side, in one run:

* mapping loop: gradient steps/s of the library's loop (``training.fit_maps``, with its
  logging, NaN checks and selection) against a bare PyTorch loop doing the same
  forward/backward work on the same networks, at batch 32 and 256; and the library's
  loop with K = 1, 2, 5 seeds batched (the cost of a seed);
* optimiser: the bare loop with torch's default Adam, its fused kernel (``train.fused_adam``)
  and ``torch.compile``'d losses (compile time apart);
* torch threads: the loop with 1 and 2 threads, alone and beside a busy process;
* collection: transitions/s of ``collect`` against a bare ``env.step`` loop on the same
  env in one process, with 1 and 2 workers;
* evaluation: env steps/s of ``evaluate_transfer`` / ``evaluate_in_env`` against a bare
  loop of the same policy, maps and env, one episode at a time and 10 side by side
  (``num_envs``);
* memory: resident memory of 1M-transition datasets and what a fit's samplers add to it
  (a clean process each), against the raw float32 arrays.

Mapping-loop rows use halfcheetah-3leg's dims (19/6 -> 25/9) and network sizes on random
data: the loop's speed depends on the dims and batch, not on what the data holds.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import multiprocessing
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

import morphtransfer_envs  # noqa: F401
from morphtransfer import Transitions, collect, load_transfer_config
from morphtransfer.maps import build_model
from morphtransfer.methods import get_method
from morphtransfer.training import domain_tensors, fit_maps

REPO = Path(__file__).resolve().parent.parent
PAIRS = {"halfcheetah-3leg": ("MorphTransfer/HalfCheetah-v0", "MorphTransfer/HalfCheetah3Leg-v0"),
         "swimmer-4link": ("MorphTransfer/Swimmer-v0", "MorphTransfer/Swimmer4Link-v0"),
         "ant-5leg": ("MorphTransfer/Ant-v0", "MorphTransfer/Ant5Leg-v0")}


def random_transitions(n: int, obs_dim: int, act_dim: int, seed: int) -> Transitions:
    rng = np.random.default_rng(seed)
    obs = rng.normal(size=(n, obs_dim)).astype(np.float32)
    next_obs = (obs + 0.1 * rng.normal(size=(n, obs_dim))).astype(np.float32)
    episode = (np.arange(n) // 1000).astype(np.int32)
    meta = {"action_space": {"shape": [act_dim], "low": [-1.0] * act_dim, "high": [1.0] * act_dim, "dtype": "float32"}}
    return Transitions(obs, rng.uniform(-1, 1, (n, act_dim)).astype(np.float32), next_obs, episode, np.zeros(n, bool), meta)


def spaces(obs_dim: int, act_dim: int):
    return gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32), gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)


def library_loop(steps: int, batch: int, members: int, n: int = 50_000, fused_adam: bool = False) -> dict[str, float]:
    """Gradient steps/s of fit_maps' two ecc phases (all K members at once), inverse models excluded."""
    config = load_transfer_config("halfcheetah-3leg", overrides=[
        "inverse_dynamics.steps=1", "train.iterations=1", f"train.phase1_steps={steps}", f"train.phase2_steps={steps}",
        f"train.batch_size={batch}", f"train.select_every={max(1, steps // 2)}", f"train.fused_adam={fused_adam}",
        "selection.criterion=unpaired"])  # random data and no policy to roll out: the held-out terms, as perf.json was timed
    seeds = list(range(members))
    model = build_model(config, spaces(19, 6), spaces(25, 9), seeds)
    data = [(random_transitions(n, 19, 6, s), random_transitions(n, 25, 9, 100 + s)) for s in seeds]
    split = [(s.split(0.05, seed=k), t.split(0.05, seed=k)) for k, (s, t) in enumerate(data)]
    configs = [dataclasses.replace(config, seed=s) for s in seeds]
    reports = fit_maps(model, get_method("ecc"), configs,
                       [a[0][0] for a in split], [a[1][0] for a in split], [a[0][1] for a in split], [a[1][1] for a in split],
                       progress=False)
    rates = {t["phase"].split(" ", 2)[2].split(" ")[0]: t["grad_steps_per_s"] for t in reports[0].throughput}
    return {"phase1": rates["phase1"], "phase2": rates["phase2"]}


def bare_loop(steps: int, batch: int, n: int = 50_000, fused_adam: bool = False, compiled: bool = False) -> dict[str, float]:
    """The same networks and terms as ecc's phases, in the plainest loop: sample, forward, backward, step.

    ``compiled``: the loss functions through ``torch.compile`` (its compile time, the
    first 10 steps of each phase, is reported apart and left out of the rate).
    """
    from morphtransfer import losses

    config = load_transfer_config("halfcheetah-3leg")
    m = build_model(config, spaces(19, 6), spaces(25, 9), [0])
    src, tgt = random_transitions(n, 19, 6, 0), random_transitions(n, 25, 9, 1)
    sx, ty = domain_tensors(src, tgt)
    X, A, XN, Y, U, YN = sx["x"], sx["a"], sx["x_next"], ty["y"], ty["u"], ty["y_next"]
    m.inv_X.freeze(), m.inv_Y.freeze()
    fused = fused_adam or None
    opt = torch.optim.Adam(m.state_map_parameters() + m.action_map_parameters(), lr=1e-4, betas=(0.5, 0.999), fused=fused)
    opt_d = torch.optim.Adam(m.discriminator_parameters(), lr=1e-3, betas=(0.5, 0.999), fused=fused)
    gen = torch.Generator().manual_seed(0)

    def discriminator_loss(x, y):
        with torch.no_grad():
            fx, gy = m.F(x), m.G(y)
        return losses.adversarial_discriminator_loss(m.D_X(x), m.D_X(gy)) + losses.adversarial_discriminator_loss(m.D_Y(y), m.D_Y(fx))

    def phase1_loss(x, y):
        return 10 * (losses.adversarial_generator_loss(m.D_X(m.G(y))) + losses.adversarial_generator_loss(m.D_Y(m.F(x)))) + \
            50 * losses.state_cycle_loss(x, m.G(m.F(x)), y, m.F(m.G(y)), per_dim=True)

    def phase2_loss(x, a, xn, y, u, yn):
        return 50 * (losses.effect_cycle_loss(*m.inv_Y(m.F(x), m.F(xn)), *m.H(x, a), per_dim=True)
                     + losses.effect_cycle_loss(*m.inv_X(m.G(y), m.G(yn)), *m.P(y, u), per_dim=True))

    if compiled:
        discriminator_loss, phase1_loss, phase2_loss = (torch.compile(f) for f in (discriminator_loss, phase1_loss, phase2_loss))
    warmup = 10 if compiled else 0
    out = {}
    for phase in ("phase1", "phase2"):
        start = time.perf_counter()
        for i in range(steps + warmup):
            if compiled and i == warmup:
                out[f"{phase}_compile_s"], start = time.perf_counter() - start, time.perf_counter()
            ix, iy = torch.randint(0, n, (batch,), generator=gen), torch.randint(0, n, (batch,), generator=gen)
            x, a, xn, y, u, yn = X[ix][None], A[ix][None], XN[ix][None], Y[iy][None], U[iy][None], YN[iy][None]
            if phase == "phase1":
                d = discriminator_loss(x, y)
                opt_d.zero_grad(set_to_none=True)
                d.sum().backward()
                opt_d.step()
                loss = phase1_loss(x, y)
            else:
                loss = phase2_loss(x, a, xn, y, u, yn)
            opt.zero_grad(set_to_none=True)
            loss.sum().backward()
            opt.step()
        out[phase] = steps / (time.perf_counter() - start)
    return out


def optimizer_rows(steps: int, compile_too: bool) -> list[dict]:
    """The bare loop at batch 32 with torch's default Adam, its fused kernel and torch.compile'd losses."""
    rows = []
    variants = [("default Adam", {}), ("fused Adam", {"fused_adam": True})] + ([("torch.compile", {"compiled": True})] if compile_too else [])
    for name, kw in variants:
        r = bare_loop(steps, 32, **kw)
        rows.append({"bare loop": name, "phase1": r["phase1"], "phase2": r["phase2"],
                     "compile_s": r.get("phase1_compile_s", 0.0) + r.get("phase2_compile_s", 0.0)})
    return rows


def _busy(stop) -> None:
    """A pure-Python busy loop (another job on the machine) until ``stop`` is set."""
    while not stop.is_set():
        x = 0
        for _ in range(1_000_000):
            x += 1


def threads_rows(steps: int) -> list[dict]:
    rows = []
    for busy in (False, True):
        stop = multiprocessing.Event()
        proc = multiprocessing.Process(target=_busy, args=(stop,)) if busy else None
        if proc:
            proc.start()
        try:
            for threads in (1, 2):
                torch.set_num_threads(threads)
                rows.append({"threads": threads, "beside_busy_process": busy, **library_loop(steps, 32, 1)})
        finally:
            if proc:
                stop.set()
                proc.join()
    torch.set_num_threads(1)
    return rows


def bare_env_rate(env_id: str, steps: int) -> float:
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def collection_rows(episodes: int, bare_steps: int) -> list[dict]:
    rows = []
    for ids in PAIRS.values():
        for env_id in ids:
            bare = bare_env_rate(env_id, bare_steps)
            row = {"env": env_id, "bare_steps_per_s": bare}
            for workers in (1, 2):
                start = time.perf_counter()
                data = collect(env_id, episodes, seed=0, workers=workers, progress=False)
                rate = len(data) / (time.perf_counter() - start)
                row[f"collect_w{workers}_per_s"] = rate
                row[f"collect_w{workers}_share_of_bare_x_workers"] = rate / (bare * workers)
            rows.append(row)
    return rows


def evaluation_rows(episodes: int, side_by_side: int) -> list[dict]:
    from morphtransfer import CrossDomainTransferWrapper, evaluate_transfer
    from morphtransfer.evaluation import evaluate_in_env
    from morphtransfer.zoo import load_policy

    model = REPO / "results" / "halfcheetah-3leg-ecc-prior-l1-seed0" / "model.pt"
    source_id, target_id = PAIRS["halfcheetah-3leg"]
    policy = load_policy(source_id)
    wrapper = CrossDomainTransferWrapper.load(model, gym.make(target_id))
    maps = wrapper.maps
    rows = []

    def timed(fn) -> float:
        start = time.perf_counter()
        steps = fn()
        return steps / (time.perf_counter() - start)

    def library_transfer(num_envs: int = 1) -> int:
        n = side_by_side if num_envs > 1 else episodes
        return sum(evaluate_transfer(wrapper, policy, episodes=n, seed=0, progress=False, num_envs=num_envs,
                                     make_env=lambda: gym.make(target_id))["episode_lengths"])

    def bare_transfer() -> int:
        env, steps = gym.make(target_id), 0
        for k in range(episodes):
            y, _ = env.reset(seed=k)
            done = False
            while not done:
                x = maps.translate_observation(y)
                u = maps.translate_action(x, policy.predict(x, deterministic=True)[0])
                y, _, terminated, truncated, _ = env.step(u)
                steps, done = steps + 1, terminated or truncated
        return steps

    def library_in_env(env_id: str, pol, num_envs: int = 1) -> int:
        n = side_by_side if num_envs > 1 else episodes
        return sum(evaluate_in_env(gym.make(env_id), pol, episodes=n, seed=0, num_envs=num_envs,
                                   make_env=lambda: gym.make(env_id))["episode_lengths"])

    def bare_in_env(env_id: str, pol) -> int:
        env, steps = gym.make(env_id), 0
        for k in range(episodes):
            obs, _ = env.reset(seed=k)
            env.action_space.seed(k)
            done = False
            while not done:
                action = env.action_space.sample() if pol is None else pol.predict(obs, deterministic=True)[0]
                obs, _, terminated, truncated, _ = env.step(action)
                steps, done = steps + 1, terminated or truncated
        return steps

    for name, lib, bare in (("transferred (halfcheetah-3leg)", library_transfer, bare_transfer),
                            ("oracle (source policy in source)", lambda n=1: library_in_env(source_id, policy, n), lambda: bare_in_env(source_id, policy)),
                            ("random actions in the target", lambda n=1: library_in_env(target_id, None, n), lambda: bare_in_env(target_id, None))):
        one, bare_rate, batched = timed(lib), timed(bare), timed(functools.partial(lib, side_by_side))
        rows.append({"rollouts": name, "library_steps_per_s": one, "bare_steps_per_s": bare_rate,
                     f"library_{side_by_side}_envs_steps_per_s": batched, f"{side_by_side}_envs_over_bare": batched / bare_rate})
    return rows


def _rss_mb() -> tuple[float, float]:
    """(current, peak) resident memory of this process, from /proc."""
    fields = dict(line.split(":", 1) for line in Path("/proc/self/status").read_text().splitlines() if ":" in line)
    return int(fields["VmRSS"].split()[0]) / 1024, int(fields["VmHWM"].split()[0]) / 1024


def memory_child(n: int, obs_dim: int, act_dim: int, members: int) -> dict:
    """In a fresh process: what the fit's samplers add to ``members`` datasets of n transitions."""
    from morphtransfer.training import MemberSampler, raw_tensors

    base, _ = _rss_mb()
    data = [random_transitions(n, obs_dim, act_dim, k) for k in range(members)]
    Path("/proc/self/clear_refs").write_text("5")  # reset the peak: what follows is the fit's alone
    with_data, _ = _rss_mb()
    norms = [d.normalizer for d in data]
    sampler = MemberSampler([raw_tensors(d) for d in data], 32, [torch.Generator().manual_seed(k) for k in range(members)],
                            {"x": norms, "x_next": norms})
    sampler()
    held, peak = _rss_mb()
    raw = sum(d.obs.nbytes + d.actions.nbytes + d.next_obs.nbytes for d in data) / 2**20
    return {"raw_array_mb": raw, "datasets_rss_mb": with_data - base, "fit_adds_mb": held - with_data, "peak_over_datasets_mb": peak - with_data}


def memory_rows(n: int) -> list[dict]:
    """Resident memory of n transitions per dataset and of what a fit adds to it, in a clean process each."""
    import subprocess
    import sys

    rows = []
    for name, (obs_dim, act_dim) in (("halfcheetah-3leg target", (25, 9)), ("ant-5leg target", (129, 10))):
        for members in (1, 5):
            out = subprocess.run([sys.executable, __file__, "--memory-child", str(n), str(obs_dim), str(act_dim), str(members)],
                                 capture_output=True, text=True, check=True)
            rows.append({"dataset": name, "transitions": n, "seeds": members, **json.loads(out.stdout.strip().splitlines()[-1])})
    return rows


def markdown(title: str, rows: list[dict]) -> str:
    if not rows:
        return ""
    keys = list(rows[0])
    fmt = lambda v: f"{v:.3g}" if isinstance(v, float) else str(v)  # noqa: E731
    lines = [f"### {title}", "", "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r[k]) for k in keys) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--short", action="store_true", help="few steps and episodes: every table, in about a minute")
    parser.add_argument("--json", type=Path, help="write the measurements here")
    parser.add_argument("--skip", action="append", default=[],
                        choices=["loop", "optimizer", "threads", "collection", "evaluation", "memory"])
    parser.add_argument("--memory-child", nargs=4, type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.memory_child:
        print(json.dumps(memory_child(*args.memory_child)))
        return
    torch.set_num_threads(1)
    steps = 30 if args.short else 1000
    result: dict = {"machine": f"{platform.machine()}, {os.cpu_count()} CPU cores, torch {torch.__version__}", "short": args.short,
                    "command": "python benchmarks/perf.py" + (" --short" if args.short else "")}
    tables = {}
    if "loop" not in args.skip:
        rows = []
        for batch in (32, 256):
            n = steps if batch == 32 else max(10, steps // 4)  # batch 256 is ~3x slower a step
            bare = bare_loop(n, batch)
            lib = {k: library_loop(n, batch, k) for k in (1, 2, 5)}
            fused = {k: library_loop(n, batch, k, fused_adam=True) for k in (1, 5)}
            for (k, rates), adam in [(item, "default") for item in lib.items()] + [(item, "fused") for item in fused.items()]:
                rows.append({"batch": batch, "seeds": k, "adam": adam,
                             "library_phase1": rates["phase1"], "library_phase2": rates["phase2"],
                             "bare_phase1": bare["phase1"], "bare_phase2": bare["phase2"],
                             "library_time_over_bare": (bare["phase1"] / rates["phase1"] + bare["phase2"] / rates["phase2"]) / 2,
                             "time_over_1_seed": (lib[1]["phase1"] / rates["phase1"] + lib[1]["phase2"] / rates["phase2"]) / 2})
        tables["mapping loop (gradient steps/s; a step trains every seed)"] = rows
    if "optimizer" not in args.skip:  # torch.compile's ~1 min of compiling stays out of the short mode
        tables["bare loop at batch 32: optimiser and torch.compile (gradient steps/s)"] = optimizer_rows(steps, not args.short)
    if "threads" not in args.skip:
        tables["torch threads, batch 32, 1 seed"] = threads_rows(steps)
    if "collection" not in args.skip:
        tables["collection (transitions/s)"] = collection_rows(2 if args.short else 40, 2000 if args.short else 40_000)
    if "evaluation" not in args.skip:
        tables["evaluation (env steps/s)"] = evaluation_rows(1 if args.short else 3, 2 if args.short else 10)
    if "memory" not in args.skip:
        tables["memory (MB, resident)"] = memory_rows(20_000 if args.short else 1_000_000)
    result["tables"] = tables
    print(f"machine: {result['machine']}\n")
    for title, rows in tables.items():
        print(markdown(title, rows))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2) + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
