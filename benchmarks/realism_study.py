"""How many rollout episodes does state realism need, and which form of it ranks checkpoints best?

    python benchmarks/realism_study.py record DUMP -- transfer ant-5leg --seeds 0-4 --out RUN ...
    python benchmarks/realism_study.py analyse DUMP RUN [--evaluate] [--json OUT.json] > OUT.md

``record`` runs a ``morphtransfer`` command (normally ``transfer`` with ``realism`` among the
recorded criteria) and keeps, for every checkpoint the realism score rolls out, each
episode's translated states G(y_t), its length and its target return, plus the maps
themselves, under ``DUMP/seedS/ckNN.{npz,pt}`` (and the source policy's own states in
``DUMP/source.npz``). The command itself runs unchanged: the rollouts are the ones its
realism score makes, episode ``k`` from seed ``rollout seed + k``.

``analyse`` recomputes each realism form on the first ``n`` of those episodes, for several
``n``, and reports per seed Spearman's rank correlation with the target return (lower
score, higher return: the wanted sign is negative) of the run's own 3-episode label and
of the same checkpoint's return over all its recorded episodes, and the checkpoint each
form picks. ``--evaluate`` also evaluates each pick on the run's 10 evaluation episodes
(the saved maps through the wrapper). The returns are read for the study only; no score
reads them.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import spearmanr

from morphtransfer import evaluation
from morphtransfer.config import REALISM_REFERENCES
from morphtransfer.training import rank_sum


def record(dump: Path, argv: list[str]) -> int:
    """Run ``morphtransfer argv`` with every realism rollout's episodes and maps kept under ``dump``."""
    from morphtransfer import cli
    from morphtransfer.wrapper import CrossDomainTransferWrapper

    counters: dict[int, int] = {}
    visited = evaluation.visited_episodes

    def visited_episodes(env: Any, *args: Any, **kwargs: Any) -> list[evaluation.VisitedEpisode]:
        episodes = visited(env, *args, **kwargs)
        kept = dict(states=np.concatenate([e.states for e in episodes]).astype(np.float32),
                    lengths=np.array([len(e.states) for e in episodes]), returns=np.array([e.ret for e in episodes]))
        if isinstance(env, CrossDomainTransferWrapper):
            member = env.maps.config.seed
            k = counters[member] = counters.get(member, -1) + 1
            folder = dump / f"seed{member}"
            folder.mkdir(parents=True, exist_ok=True)
            np.savez_compressed(folder / f"ck{k:02d}.npz", **kept)
            env.maps.save(folder / f"ck{k:02d}.pt")
        else:
            dump.mkdir(parents=True, exist_ok=True)
            np.savez_compressed(dump / "source.npz", **kept)
        return episodes

    evaluation.visited_episodes = visited_episodes  # the realism scores' rollouts, source and translated, all go through it
    try:
        return cli.main(argv)
    finally:
        evaluation.visited_episodes = visited


def _episodes(npz: Any, n: int) -> np.ndarray:
    """The states of the first ``n`` episodes of a recorded rollout."""
    return np.asarray(npz["states"][: int(np.sum(npz["lengths"][:n]))], dtype=np.float64)


def _reference(source: Any, n: int, reference: str) -> tuple[np.ndarray, np.ndarray]:
    """The source policy's states of its first ``n`` recorded episodes, as ``selection.realism_reference`` keeps them,
    and those episodes' lengths."""
    keep = evaluation.typical_episodes(source["returns"][:n]) if reference == "typical" else np.ones(n, dtype=bool)
    bounds = [(a, b) for (a, b), k in zip(_bounds(source["lengths"][:n]), keep) if k]
    return np.concatenate([np.asarray(source["states"][a:b], dtype=np.float64) for a, b in bounds]), np.array([b - a for a, b in bounds])


def per_episode_median(translated: np.ndarray, lengths: np.ndarray, source: np.ndarray, drop: list[int] | None) -> float:
    """The median over episodes of each episode's state realism: one episode gone wrong moves it little."""
    return float(np.median([evaluation.state_realism(translated[a:b], source, drop=drop) for a, b in _bounds(lengths)]))


def transition_realism(translated: np.ndarray, lengths: np.ndarray, source: np.ndarray, source_lengths: np.ndarray,
                       drop: list[int] | None) -> float:
    """:func:`~morphtransfer.evaluation.nearest_state_realism` of within-episode transitions ``[x_t, x_t+1]`` rather
    than states: a gait's direction of travel through its states as well as the states."""
    dims = translated.shape[1]
    both = None if drop is None else [*drop, *(d + dims for d in drop)]
    return evaluation.nearest_state_realism(_transitions(translated, lengths), _transitions(source, source_lengths), drop=both)


def _first_steps(lengths: np.ndarray) -> np.ndarray:
    """The rows of every step but each episode's last: the ``t`` of each within-episode transition."""
    return np.concatenate([np.arange(start, end - 1) for start, end in _bounds(lengths)])


def _transitions(states: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Each within-episode transition as one row ``[x_t, x_t+1]``."""
    first = _first_steps(lengths)
    return np.concatenate([states[first], states[first + 1]], axis=1)


def _bounds(lengths: np.ndarray) -> list[tuple[int, int]]:
    """Each episode's ``(start, end)`` rows in its rollout's stacked states."""
    ends = np.cumsum(lengths)
    return list(zip(np.concatenate([[0], ends[:-1]]).tolist(), ends.tolist()))


def closed_loop(maps: Any, policy: Any, translated: np.ndarray, lengths: np.ndarray) -> float:
    """The closed-loop effect error of kept episodes: :func:`morphtransfer.pairing.episodes_effect_error` of each
    translated transition (G(y_t), a_t = pi(G(y_t)), G(y_t+1)) within an episode."""
    from morphtransfer.pairing import episodes_effect_error

    return episodes_effect_error(maps, policy, [translated[start:end] for start, end in _bounds(lengths)])


def effect_realism(translated_error: np.ndarray, home_error: np.ndarray) -> np.ndarray:
    """:func:`morphtransfer.pairing.effect_realism` of errors already computed: ``|log(e_translated / e_home)|``, each
    checkpoint's closed-loop effect error against its maps' error on the source policy's own transitions."""
    return np.abs(np.log(np.asarray(translated_error) / np.asarray(home_error)))


def action_realism(policy: Any, translated: np.ndarray, source: np.ndarray) -> float:
    """:func:`~morphtransfer.evaluation.nearest_state_realism` of the source policy's actions on the translated states
    against its actions on its own: whether the policy, reading the translations, acts as it does at home."""
    act = lambda x: evaluation.predict_batch(policy, x.astype(np.float32), True).astype(np.float64)  # noqa: E731
    return evaluation.nearest_state_realism(act(translated), act(source))


Form = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int], float]


def forms(drop: list[int] | None, policy: Any) -> dict[str, Form]:
    """Each realism form studied: ``(translated, lengths, source, source_lengths, checkpoint) -> score``."""
    return {
        "realism": lambda t, lengths, s, s_lengths, k: evaluation.state_realism(t, s, drop=drop),
        "realism-nearest": lambda t, lengths, s, s_lengths, k: evaluation.nearest_state_realism(t, s, drop=drop),
        "realism-nearest-transition": lambda t, lengths, s, s_lengths, k: transition_realism(t, lengths, s, s_lengths, drop),
        "realism-nearest-action": lambda t, lengths, s, s_lengths, k: action_realism(policy, t, s),
        "realism-episode-median": lambda t, lengths, s, s_lengths, k: per_episode_median(t, lengths, s, drop),
    }


def analyse(dump: Path, run: Path, episode_counts: list[int], evaluate: bool, with_closed_loop: bool = False) -> dict[str, Any]:
    """Every form at every episode count, per seed: Spearman with both labels, the pick, its label and evaluation.

    ``with_closed_loop`` adds the closed-loop effect error of the same episodes (each checkpoint's maps loaded, the
    pair's source policy acting), alone, as :func:`effect_realism` and as the :func:`~morphtransfer.training.rank_sum` of that
    and nearest-state realism (the library's ``effect-realism+realism-nearest``)."""
    import morphtransfer_envs
    from morphtransfer import load_maps, zoo

    source = np.load(dump / "source.npz")
    policy = None
    out: dict[str, Any] = {"run": str(run), "episode_counts": episode_counts, "per_seed": []}
    for folder in sorted(dump.glob("seed*"), key=lambda p: int(p.name[4:])):
        seed = int(folder.name[4:])
        result = json.loads((run / f"seed{seed}" / "results.json").read_text())
        config = json.loads((run / f"seed{seed}" / "config.json").read_text())
        drop = config["selection"]["realism_drop"] or None
        checkpoints = result["checkpoints"]
        rollouts = [np.load(folder / f"ck{k:02d}.npz") for k in range(len(checkpoints))]
        label = np.array([-c["scores"]["target-return"] for c in checkpoints])
        own = np.array([float(np.mean(r["returns"])) for r in rollouts])
        row: dict[str, Any] = {"seed": seed, "checkpoints": len(checkpoints), "best_label": float(label.max()),
                               "label_episodes": config["selection"]["target_return_episodes"],
                               "episodes_recorded": int(len(rollouts[0]["lengths"])), "forms": {}}
        recorded = np.array([c["scores"]["realism"] for c in checkpoints])
        policy = policy or zoo.load_policy(morphtransfer_envs.get_pair(result["pair"]).source_id)
        every = forms(drop, policy)
        if with_closed_loop:
            maps = [load_maps(folder / f"ck{k:02d}.pt") for k in range(len(checkpoints))]
            every["closed-loop"] = lambda t, lengths, s, s_lengths, k, maps=maps, policy=policy: closed_loop(maps[k], policy, t, lengths)
        run_reference = config["selection"].get("realism_reference", "all")
        for name, form in every.items():
            for n, reference in itertools.product(episode_counts, REALISM_REFERENCES if name != "closed-loop" else ("all",)):
                src, src_lengths = _reference(source, n, reference)
                scores = np.array([form(_episodes(r, n), r["lengths"][:n], src, src_lengths, k) for k, r in enumerate(rollouts)])
                if name == "realism" and n == row["episodes_recorded"] and reference == run_reference:  # the dump lines up with the run's checkpoints
                    row["recorded_matches"] = bool(np.allclose(scores, recorded, rtol=1e-4))
                row["forms"][f"{name}@{n}" + (", typical source" if reference == "typical" else "")] = _ranked(scores, label, own, checkpoints)
        if with_closed_loop:  # effect realism: the closed-loop errors above against each maps' reading of the source policy's own
            for n in episode_counts:
                home = np.array([closed_loop(m, policy, *_reference(source, n, "all")) for m in maps])
                scores = effect_realism(row["forms"][f"closed-loop@{n}"]["scores"], home)
                row["forms"][f"effect-realism@{n}"] = _ranked(scores, label, own, checkpoints)
                both = rank_sum(scores, row["forms"][f"realism-nearest@{n}"]["scores"])
                row["forms"][f"effect-realism+realism-nearest@{n}"] = _ranked(both, label, own, checkpoints)
        if evaluate:
            row["evaluated"] = _evaluate_picks(folder, result, row["forms"])
        out["per_seed"].append(row)
    return out


def _ranked(scores: np.ndarray, label: np.ndarray, own: np.ndarray, checkpoints: list[dict[str, Any]]) -> dict[str, Any]:
    """A form's scores over a seed's checkpoints, their Spearman with both labels, and the checkpoint they pick."""
    pick = int(np.argmin(scores))
    return {"scores": scores.tolist(), "spearman_label": float(spearmanr(scores, label)[0]), "spearman_own": float(spearmanr(scores, own)[0]),
            "pick": pick, "pick_step": checkpoints[pick]["step"], "pick_label": float(label[pick])}


def _evaluate_picks(folder: Path, result: dict[str, Any], picks: dict[str, Any]) -> dict[str, float]:
    """Each distinct pick's return on the run's evaluation episodes (``morphtransfer evaluate`` of its saved maps, with
    the held motors blended first where the config's table gives ``held_blend`` rows, as the run does after its pick)."""
    import contextlib
    import tempfile

    from morphtransfer import cli, load_maps
    from morphtransfer.pairing import blend_held

    done: dict[int, float] = {}
    for form in picks.values():
        k = form["pick"]
        if k not in done:
            with tempfile.TemporaryDirectory() as out, contextlib.redirect_stdout(sys.stderr):
                model = folder / f"ck{k:02d}.pt"
                maps = load_maps(model)
                if maps.config.action_prior.held_blend:
                    model = Path(out) / "blended.pt"
                    blend_held(maps)[0].save(model)
                cli.main(["evaluate", result["pair"], "--model", str(model), "--episodes",
                          str(result["transfer"]["episodes"]), "--no-baselines", "--out", out])
                done[k] = json.loads((Path(out) / "results.json").read_text())["transfer"]["return_mean"]
    return {name: done[form["pick"]] for name, form in picks.items()}


def markdown(study: dict[str, Any]) -> str:
    """The study as tables: per form and episode count, Spearman per seed and its mean, and the picks."""
    seeds = study["per_seed"]
    names = list(seeds[0]["forms"])
    lines = [f"Run: `{study['run']}`; Spearman of each score with the run's {seeds[0]['label_episodes']}-episode label (and with the mean return "
             f"of all {seeds[0]['episodes_recorded']} recorded episodes), per seed; negative is the wanted sign.", "",
             "| score | " + " | ".join(f"seed {s['seed']}" for s in seeds) + " | mean (label) | mean (own) |" +
             (" evaluated picks, mean ± std |" if "evaluated" in seeds[0] else ""),
             "|---|" + "---|" * (len(seeds) + 2) + ("---|" if "evaluated" in seeds[0] else "")]
    for name in names:
        cells = [f"{s['forms'][name]['spearman_label']:.2f} ({s['forms'][name]['spearman_own']:.2f})" for s in seeds]
        mean_label = np.mean([s["forms"][name]["spearman_label"] for s in seeds])
        mean_own = np.mean([s["forms"][name]["spearman_own"] for s in seeds])
        line = f"| {name} | " + " | ".join(cells) + f" | {mean_label:.2f} | {mean_own:.2f} |"
        if "evaluated" in seeds[0]:
            ev = [s["evaluated"][name] for s in seeds]
            line += " " + " / ".join(f"{v:.1f}" for v in ev) + f" = {np.mean(ev):.1f} ± {np.std(ev):.1f} |"
        lines.append(line)
    lines += ["", "Whether each seed's dump lines up with its run (realism over every recorded episode equals the run's "
              "recorded score at every checkpoint): " + ", ".join(f"seed {s['seed']} {s.get('recorded_matches')}" for s in seeds)]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["record"]:
        if len(argv) < 3 or "--" not in argv:
            raise SystemExit("usage: realism_study.py record DUMP -- MORPHTRANSFER_ARGS...")
        split = argv.index("--")
        return record(Path(argv[1]), argv[split + 1:])
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", choices=["analyse"])
    parser.add_argument("dump", type=Path)
    parser.add_argument("run", type=Path)
    parser.add_argument("--episodes", default="1,2,3,5,10", help="episode counts, comma-separated")
    parser.add_argument("--evaluate", action="store_true", help="evaluate each pick on the run's evaluation episodes")
    parser.add_argument("--closed-loop", action="store_true",
                        help="add the closed-loop effect error of the same episodes, alone and against the source policy's own")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    study = analyse(args.dump, args.run, [int(n) for n in args.episodes.split(",")], args.evaluate, args.closed_loop)
    if args.json:
        args.json.write_text(json.dumps(study, indent=1))
    print(markdown(study) + f"\ncommand: python benchmarks/realism_study.py {' '.join(argv)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
