"""Generate the results tables of README.md and results/README.md from the committed result files.

    python benchmarks/summarize.py            # print every table
    python benchmarks/summarize.py --write    # rewrite the tables in place (between their markers)
    python benchmarks/summarize.py --check    # exit 1 if a committed table is out of date (a test runs this)

Inputs: ``results/*/results.json`` (what ``morphtransfer transfer PAIR --seed S --out
results/NAME`` wrote), ``results/batched/*/`` (``--seeds 0-4``), ``results/handmade-maps.json`` (``benchmarks/handmade_maps.py``) and
``results/synthetic/runs.jsonl`` (``benchmarks/synthetic_sweep.sh``), ``results/synthetic/discovery.json``
(``benchmarks/discover_pairing.py``), ``results/reference-rows.json`` (``benchmarks/reference_rows.py``), ``results/rounds/*.json`` (``benchmarks/rounds_study.py``), ``results/bench/table1/results.json`` (``morphtransfer bench``), ``results/dcc-minutes/*/`` and ``results/pick-of-three/*/`` (``morphtransfer transfer``). A table sits in a
Markdown file between ``<!-- summarize:NAME -->`` and ``<!-- /summarize -->``.
"""

from __future__ import annotations

import argparse
import json
import re
import statistics
import sys
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
RESULTS = REPO / "results"

#: Table I of the paper (5 seeds x 10 episodes, target-return selection): ECC mean, std, oracle.
PAPER_ECC = {"halfcheetah-3leg": (1981, 73, 6773), "swimmer-4link": (207, 22, 302), "ant-5leg": (872, 78, 4320)}
#: The robot-arm pairs, whose Table I rows come from their own bench (``benchmarks/arms.yaml``).
ARM_PAIRS = ("jaco-kinova3", "ur5e-panda")
#: The recipe of the headline table: the public code's (`--preset public-code`), the best measured over seeds.
HEADLINE_RECIPE = "ecc-prior-l1"


def _runs() -> dict[str, dict]:
    return {p.parent.name: json.loads(p.read_text()) for p in sorted(RESULTS.glob("*/results.json"))}


def _fmt(d: dict) -> str:
    return f"{d['return_mean']:.1f} ± {d['return_std']:.1f}" if d else "-"


def runs_table() -> list[str]:
    """Every committed MuJoCo run, one row each."""
    out = ["| run | pair | method | seed | transferred return | oracle (source) | random (target) | alignment L1 / L2 | selection | fit time |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in _runs().items():
        t, o, rnd = r["transfer"], r.get("oracle_in_source", {}), r.get("random_policy_in_target", {})
        sel = r.get("selection", {}).get("criterion", "?")
        out.append(f"| {name} | {r['pair']} | {r['method']} | {r['seed']} | {_fmt(t)} | {_fmt(o)} | {_fmt(rnd)} | "
                   f"{t['alignment_l1_mean']:.3f} / {t['alignment_l2_mean']:.3f} | {sel} | {r.get('fit_seconds', '-')} s |")
    return out


def _by_recipe() -> dict[str, dict[int, dict]]:
    groups: dict[str, dict[int, dict]] = defaultdict(dict)
    for name, r in _runs().items():
        if re.search(r"-seed\d+$", name):
            groups[re.sub(r"-seed\d+$", "", name)][r["seed"]] = r
    return groups


def seeds_table() -> list[str]:
    """One row per recipe run on several seeds: per-seed means, and their mean and std."""
    out = ["| recipe | seeds | per-seed mean returns | mean ± std over seeds |", "|---|---|---|---|"]
    for name, by_seed in sorted(_by_recipe().items()):
        if len(by_seed) < 2:
            continue
        values = [by_seed[s]["transfer"]["return_mean"] for s in sorted(by_seed)]
        out.append(f"| {name} | {', '.join(map(str, sorted(by_seed)))} | {' / '.join(f'{v:.1f}' for v in values)} | "
                   f"{statistics.mean(values):.1f} ± {statistics.pstdev(values):.1f} |")
    return out


def headline_table() -> list[str]:
    """Per pair: the headline recipe over its seeds, the references, and the paper's ECC."""
    handmade = json.loads((RESULTS / "handmade-maps.json").read_text())["pairs"]
    path = RESULTS / "reference-rows.json"  # benchmarks/reference_rows.py
    still = {p: r["still_in_target"]["return_mean"] for p, r in json.loads(path.read_text())["pairs"].items()} if path.exists() else {}
    out = ["| pair | ours: `--preset public-code`, per seed | over seeds | oracle | random | holding still | hand-made maps | "
           "paper's ECC (oracle) | ours / paper |", "|---|---|---|---|---|---|---|---|---|"]
    recipes = _by_recipe()
    for pair, (paper, paper_std, paper_oracle) in PAPER_ECC.items():
        by_seed = recipes.get(f"{pair}-{HEADLINE_RECIPE}", {})
        if not by_seed:
            continue
        values = [by_seed[s]["transfer"]["return_mean"] for s in sorted(by_seed)]
        first = by_seed[min(by_seed)]
        hand = handmade.get(pair, {}).get("handmade_maps")
        hand_text = f"{hand['return_mean']:.1f}" if hand else "–"
        mean = statistics.mean(values)
        out.append(
            f"| {pair} | {' / '.join(f'{v:.1f}' for v in values)} (seeds {min(by_seed)}–{max(by_seed)}) | "
            f"**{mean:.1f} ± {statistics.pstdev(values):.1f}** | {first['oracle_in_source']['return_mean']:.1f} | "
            f"{first['random_policy_in_target']['return_mean']:.1f} | {f'{still[pair]:.1f}' if pair in still else '–'} | {hand_text} | "
            f"{paper} ± {paper_std} ({paper_oracle}) | {mean / paper:.2f} |")
    return out


def _synthetic_label(r: dict) -> str:
    parts = [f"`{r['method']}`"] + [f"`--preset {p}`" for p in r["presets"]] + [f"`--set {o}`" for o in r["overrides"]]
    if r["target_kwargs"].get("action_scale"):
        parts.append(f"target motor scale {r['target_kwargs']['action_scale']} (motor 0 reversed)")
    parts += [f"`--env {k}={v}`" for k, v in r["env_kwargs"].items()]
    return ", ".join(parts)


def synthetic_table() -> list[str]:
    """The synthetic known-answer fits: G and H errors at seed 0, return kept per seed."""
    groups: dict[str, dict[int, dict]] = defaultdict(dict)
    for line in (RESULTS / "synthetic" / "runs.jsonl").read_text().splitlines():
        r = json.loads(line)
        groups[_synthetic_label(r)][r["seed"]] = r
    out = ["| recipe | G error (px, py, vx, vy), seed 0 | H error / \\|S\\|, seed 0 | return kept, per seed |", "|---|---|---|---|"]
    for label, by_seed in groups.items():
        first = by_seed[min(by_seed)]
        kept = " / ".join(f"{by_seed[s]['return_kept']:.0%}" for s in sorted(by_seed))
        out.append(f"| {label} | {', '.join(f'{e:.2f}' for e in first['g_error_px_py_vx_vy'])} | "
                   f"{', '.join(f'{e:.2f}' for e in first['h_error_over_scale'])} | {kept} (seeds {', '.join(map(str, sorted(by_seed)))}) |")
    return out


def _transfer_runs_table(folder: str) -> Callable[[], list[str]]:
    """The ``morphtransfer transfer`` runs of ``results/<folder>/<run>-seed<S>/results.json``, per recipe, per seed and over
    seeds: single fits, the combine of an ensemble, or the member a reward-free score picked."""
    def table() -> list[str]:
        runs = {}
        for f in sorted((RESULTS / folder).glob("*-seed*/results.json")):
            r = json.loads(f.read_text())
            ensemble = r.get("ensemble")  # an ensemble's row names its combine and members
            criterion = r["selection"]["criterion"]
            if not ensemble:
                method = r["method"]
            elif ensemble.get("pick"):  # one member acts, the one a reward-free score ranked first
                method = f"{r['method']}, the {ensemble['pick']['by']} pick of {len(ensemble['seeds'])}"
            else:
                method = f"{r['method']}, {ensemble['combine']} of {len(ensemble['seeds'])}"
            if ensemble and criterion != "last":  # the members' checkpoints chosen by a score, not kept as they end
                method += f", checkpoints by {criterion}"
            runs[(r["pair"], method, r["seed"])] = r
        if not runs:
            return ["(no runs)"]
        out = ["| pair | method | seed | transferred return (episodes) | share of the oracle | share of the random-to-oracle gap | fit |",
               "|---|---|---|---|---|---|---|"]
        for key in sorted({(p, m) for p, m, _ in runs}):
            mine = [(seed, r) for (p, m, seed), r in sorted(runs.items()) if (p, m) == key]
            for seed, r in mine:
                t, o = r["transfer"], r["oracle_in_source"]["return_mean"]
                out.append(f"| {key[0]} | {key[1]} | {seed} | {t['return_mean']:.1f} ({len(t['returns'])}) | {t['return_mean'] / o:.0%} | "
                           f"{r['share_of_random_to_oracle_gap']:.0%} | {r['fit_seconds']:.0f} s |")
            xs = [r["transfer"]["return_mean"] for _, r in mine]
            o = mine[0][1]["oracle_in_source"]["return_mean"]
            out.append(f"| {key[0]} | {key[1]} | over {len(xs)} seeds | {_mean_std(xs)} | {statistics.mean(xs) / o:.0%} | | |")
        return out

    table.__doc__ = f"The transfer runs of results/{folder}/ (:func:`_transfer_runs_table`)."
    return table


def ensembles_table() -> list[str]:
    """Ensembles of saved fits (``benchmarks/ensemble_study.py``; ``results/ensembles/*.json``): each seed alone and every
    subset of a size, by the median and the mean of the members' translations."""
    out = ["| pair | fits | size | combine | mean over subsets | worst | best | subsets |", "|---|---|---|---|---|---|---|---|"]
    studies, seen = [], set()
    for path in sorted((RESULTS / "ensembles").glob("*.json"), key=lambda p: len(p.stem)):
        r = json.loads(path.read_text())
        same = (r["pair"], tuple(r["runs"]), r["episodes"], r["eval_seed"])
        if same not in seen:  # the same fits evaluated alike (a study of the realism score alone) give the same returns
            seen.add(same)
            studies.append((path, r))
    for path, r in sorted(studies):
        fits = path.stem.removeprefix(r["pair"] + "-")
        for name, cell in r["summary"].items():
            size, combine = name.split(" ")
            out.append(f"| {r['pair']} | {fits} | {size} | {'each seed alone' if combine == 'alone' else combine} | "
                       f"{cell['mean']:.1f} | {cell['min']:.1f} | {cell['max']:.1f} | {cell['subsets']} |")
    return out


def _pick_rows(r: dict) -> list[tuple[str, list[dict]]]:
    """Each group of ensembles of an ensemble study with realism scores, as (label, [one dict an ensemble]): the return of
    the member realism ranks first (what ``ensemble.pick: realism`` lets act), of the lowest of the members and the
    median, of the median, of each member, and every candidate's (score, return)."""
    groups: dict[str, list[dict]] = {}
    alone = {s["seeds"][0]: (s["realism alone"], s["alone"]) for s in r["subsets"] if len(s["seeds"]) == 1}
    found = [(f"every {len(s['seeds'])} of {len(alone)} fits", (s["realism median"], s["median"]), [alone[k] for k in s["seeds"]],
              (s["realism mean"], s["mean"])) for s in r["subsets"] if len(s["seeds"]) > 1]
    found += [(f"{len(r['ensembles'])} ensembles of {len(e['members'])} (run seeds)", (e["realism"]["median"], e["median"]),
               list(zip(e["realism"]["alone"], e["alone"])), (e["realism"]["mean"], e["mean"])) for e in r["ensembles"]]
    for label, median, members, mean in found:
        groups.setdefault(label, []).append({"pick": min(members)[1], "with_median": min([median, *members])[1], "median": median[1],
                                             "members": [v for _, v in members], "scored": [median, *members, mean]})
    return list(groups.items())


def ensemble_picks_table() -> list[str]:
    """``ensemble.pick: realism`` measured on saved fits (``ensemble_study.py --realism``): per group of ensembles, the
    return of the member the pick lets act against the median and the members (mean and best in hindsight)."""
    from selection_study import spearman

    out = ["| pair | fits | ensembles | `ensemble.pick: realism` | pick of the members and the median | the median | "
           "members alone (mean) | best member (hindsight) | Spearman, score vs return (candidates) |", "|---|---|---|---|---|---|---|---|---|"]
    for path in sorted((RESULTS / "ensembles").glob("*.json")):
        r = json.loads(path.read_text())
        if not r.get("realism"):
            continue
        fits = path.stem.removeprefix(r["pair"] + "-")
        for label, group in _pick_rows(r):
            def mean(key: str, group: list[dict] = group) -> float:
                return statistics.mean(g[key] for g in group)

            per = (" (" + " / ".join(f"{g['pick']:.1f}" for g in group) + ")") if 1 < len(group) <= 5 else ""
            scored = sorted({x for g in group for x in g["scored"]})  # a fit in several subsets counts once
            rho = spearman([a for a, _ in scored], [b for _, b in scored])
            out.append(f"| {r['pair']} | {fits} | {label} | **{mean('pick'):.1f}**{per} | {mean('with_median'):.1f} | {mean('median'):.1f} | "
                       f"{statistics.mean(v for g in group for v in g['members']):.1f} | {statistics.mean(max(g['members']) for g in group):.1f} | "
                       f"{rho:+.2f} ({len(scored)}) |")
    return out


def batched_table() -> list[str]:
    """The batched K-seed runs (``results/batched/*``): per seed and over seeds, with the action prior each used."""
    out = ["| run | pair | action prior | per-seed mean returns | mean ± std over seeds | evaluation envs | fit time |",
           "|---|---|---|---|---|---|---|"]
    for path in sorted((RESULTS / "batched").glob("*/results.json")):
        r = json.loads(path.read_text())
        first = json.loads((path.parent / f"seed{r['seeds'][0]}" / "results.json").read_text())
        config = json.loads((path.parent / f"seed{r['seeds'][0]}" / "config.json").read_text())
        envs = config["eval"].get("num_envs", 1)  # runs before episodes ran side by side: one at a time
        found = first.get("action_prior", {}).get("found_by", "given in the config")  # runs before derivation: the pair's table
        prior = "derived from the MuJoCo models" if found.startswith("derived") else "hand-written (pair config)"
        per_seed = " / ".join(f"{m['return_mean']:.1f}" for m in r["per_seed"])
        out.append(f"| {path.parent.name} | {r['pair']} | {prior} | {per_seed} (seeds {', '.join(map(str, r['seeds']))}) | "
                   f"{r['over_seeds']['return_mean']:.1f} ± {r['over_seeds']['return_std']:.1f} | {envs} | {r['fit_seconds']:.0f} s |")
    return out


def discovery_table() -> list[str]:
    """Discovery of the synthetic pair's signed pairing (``results/synthetic/discovery.json``), per seed."""
    d = json.loads((RESULTS / "synthetic" / "discovery.json").read_text())
    out = ["| seed | chosen = true | closed-loop effect error: true / best wrong | held-out score picks true | "
           "target return (oracle, read only here): chosen / best candidate | time |", "|---|---|---|---|---|---|"]
    for r in d["runs"]:
        scores, t = r["closed_loop_effect_error"], r["true"]
        wrong = min(v for i, v in enumerate(scores) if i != t)
        returns = r["target_return_oracle"]
        out.append(f"| {r['seed']} | {'yes' if r['chosen_is_true'] else 'no'} | {scores[t]:.3f} / {wrong:.3f} | "
                   f"{'yes' if r['held_out_picks_true'] else 'no'} | {returns[r['chosen']]:.1f} / {max(returns):.1f} | {r['seconds']:.0f} s |")
    return out


def _candidate(c: dict) -> str:
    """A pruned swimmer candidate by what its new motor copies: ``[0, 1, 0]``, with ``-`` where mirrored."""
    mirrored = c["source_to_target_signs"][-1] < 0
    return "[" + ", ".join(map(str, c["source_to_target"])) + "]" + (" mirrored" if mirrored else "")


def swimmer_discovery_table() -> list[str]:
    """The swimmer's open joint by discovery (``results/pairing/swimmer-4link-discovery-seed*.json``), per seed, and which
    candidate each reward-free score picks (the target return is read only to judge them)."""
    files = sorted((RESULTS / "pairing").glob("swimmer-4link-discovery-seed*.json"))
    runs = {int(f.stem.rsplit("seed", 1)[1]): json.loads(f.read_text()) for f in files}
    if not runs:
        return ["(no runs)"]
    labels = [_candidate(c) for c in next(iter(runs.values()))["candidates"]]
    scores = {"closed-loop": "closed_loop_effect_error", "realism": "realism", "held-out": "held_out_score"}
    out = ["| seed | target return of each candidate (" + " / ".join(labels) + ") | best | "
           + " | ".join(f"{k} picks" for k in scores) + " | time |", "|---|---|---|" + "---|" * len(scores) + "---|"]
    picked: dict[str, list[float]] = defaultdict(list)
    best_count: dict[str, int] = defaultdict(int)
    for seed, r in sorted(runs.items()):
        returns = r["target_return_oracle"]
        best = max(range(len(returns)), key=returns.__getitem__)
        cells = []
        for name, key in scores.items():
            if key not in r:
                cells.append("–")
                continue
            pick = min(range(len(r[key])), key=r[key].__getitem__)
            picked[name].append(returns[pick])
            best_count[name] += pick == best
            cells.append(f"{labels[pick]}: {returns[pick]:.1f}")
        out.append(f"| {seed} | " + " / ".join(f"{x:.1f}" for x in returns) + f" | {labels[best]} | " + " | ".join(cells)
                   + f" | {r['seconds']:.0f} s |")
    fixed = [_mean_std([r["target_return_oracle"][i] for r in runs.values()]) for i in range(len(labels))]
    summary = [f"{_mean_std(picked[n])} over {len(picked[n])} seeds, the best on {best_count[n]}" if picked[n] else "–"
               for n in scores]
    out.append("| mean ± std | " + " / ".join(fixed) + " | | " + " | ".join(summary) + " | |")
    return out


#: a rounds study's row: (method, rounds.policy_data) -> label
ROUND_ROWS = {("ecc-prior", "both"): "rounds: policy data of both robots", ("ecc-prior", "none"): "refinement alone (no policy data)",
              ("ecc-prior", "source"): "rounds: source policy data only", ("ecc-prior", "target"): "rounds: target policy data only",
              ("ecc-prior-relabel", "both"): "rounds + effect relabelling"}


def _round_runs() -> dict[tuple[str, str], dict[int, dict]]:
    """``results/rounds/*.json`` (benchmarks/rounds_study.py) by (pair, row), then seed."""
    rows: dict[tuple[str, str], dict[int, dict]] = defaultdict(dict)
    for path in sorted((RESULTS / "rounds").glob("*.json")):
        for run in json.loads(path.read_text())["runs"]:
            key = (run.get("method", "ecc-prior"), run["rounds"].get("policy_data", "both"))  # runs before either option: the defaults
            label = ROUND_ROWS.get(key, f"{key[0]}, policy data {key[1]}") + "".join(f"; {o}" for o in run.get("overrides", []))
            rows[run["pair"], label][run["seed"]] = run
    return rows


def _mean_std(values: list[float]) -> str:
    return f"{statistics.mean(values):.1f} ± {statistics.pstdev(values):.1f}"


def rounds_table() -> list[str]:
    """Policy-data rounds and their ablation rows: per seed the return before and after each round; over seeds."""
    out = ["| pair | row | seeds | per seed: before → after rounds 1 / 2 / 3 | mean over seeds: before → after each round | "
           "after the last round: mean ± std | worst seed / mean there | round picked by realism, per seed: return (mean) |",
           "|---|---|---|---|---|---|---|---|"]
    order = list(ROUND_ROWS.values())
    rank = lambda label: next((i for i, base in enumerate(order) if label.startswith(base)), len(order))  # noqa: E731
    for (pair, row), runs in sorted(_round_runs().items(), key=lambda kv: (kv[0][0], rank(kv[0][1]), kv[0][1])):
        seeds = sorted(runs)
        per_seed = "; ".join(f"{s}: {runs[s]['return_before']:.1f} → " + " / ".join(f"{v:.1f}" for v in runs[s]["returns"]) for s in seeds)
        before, last = [runs[s]["return_before"] for s in seeds], [runs[s]["returns"][-1] for s in seeds]
        worst = f"{min(last) / statistics.mean(last):.2f}" if statistics.mean(last) > 0 else "-"
        rounds = min(len(runs[s]["returns"]) for s in seeds)
        means = f"{statistics.mean(before):.1f} → " + " / ".join(f"{statistics.mean(runs[s]['returns'][k] for s in seeds):.1f}"
                                                              for k in range(rounds))
        out.append(f"| {pair} | {row} | {len(seeds)} | {per_seed} | {means} | {_mean_std(last)} | {worst} | {_realism_pick(runs, seeds)} |")
    return out


def _realism_pick(runs: dict[int, dict], seeds: list[int]) -> str:
    """Per seed, the state (before, or after round k) whose transferred rollouts score the lowest realism: "k: return"."""
    if not all("scores_before" in runs[s] for s in seeds):
        return "(realism not recorded)"
    picks = []
    for s in seeds:
        run = runs[s]
        scores = [run["scores_before"]["realism"], *(r["realism"] for r in run["per_round"])]
        returns = [run["return_before"], *run["returns"]]
        k = min(range(len(scores)), key=scores.__getitem__)
        picks.append((k, returns[k]))
    return "; ".join(f"{s}: r{k} {v:.1f}" for s, (k, v) in zip(seeds, picks)) + f" ({statistics.mean(v for _, v in picks):.1f})"


def synthetic_rounds_table() -> list[str]:
    """The rounds' ablation rows on the synthetic pair (``results/synthetic/rounds.json``): known-answer errors and return."""
    path = RESULTS / "synthetic" / "rounds.json"
    if not path.exists():
        return ["(not run: python benchmarks/synthetic_rounds.py --out results/synthetic/rounds.json)"]
    d = json.loads(path.read_text())
    out = ["| row | seeds | G error: fit → rounds 1 / 2 / 3 | H error: fit → rounds 1 / 2 / 3 | return: fit → rounds 1 / 2 / 3 |",
           "|---|---|---|---|---|"]
    rows: dict[str, list[dict]] = defaultdict(list)
    for run in d["runs"]:
        rows[run["row"]].append(run)
    for row, runs in rows.items():
        cells = []
        for key, digits in (("g_error", 3), ("h_error", 3), ("return", 1)):
            fit = statistics.mean(r["fit"][key] for r in runs)
            after = [statistics.mean(r["rounds"][k][key] for r in runs) for k in range(min(len(r["rounds"]) for r in runs))]
            cells.append(f"{fit:.{digits}f} → " + " / ".join(f"{v:.{digits}f}" for v in after))
        out.append(f"| {row} | {', '.join(str(r['seed']) for r in runs)} | {' | '.join(cells)} |")
    return out


#: Table I's columns in the paper's order, and how the README names them.
TABLE1_METHODS = {"ecc": "ECC as written", "ecc-nosym": "ECC w/o symmetric", "ecc-prior": "ECC, public code's recipe",
                  "dcc": "DCC", "cyclegan": "CycleGAN", "dcc-table": "DCC's state map, joint table (ours)",
                  "random": "random maps", "handmade": "hand-made maps"}


def _bench_cells(name: str) -> list[dict]:
    """The cells of a committed bench (``results/bench/NAME/results.json``)."""
    return json.loads((RESULTS / "bench" / name / "results.json").read_text())["cells"]


def table1_table() -> list[str]:
    """Table I as far as it is made (``results/bench/table1/results.json``, then the arm pairs' rows of
    ``results/bench/arms/results.json`` where that bench has run; reward-free selection): per cell the mean ± std over
    the seeds run, how many, the success rate where the task has one, and the paper's number with ours / paper."""
    cells = _bench_cells("table1") + (_bench_cells("arms") if (RESULTS / "bench" / "arms" / "results.json").exists() else [])
    by = {(c["pair"], c["method"]): c for c in cells if c["criterion"] in ("unpaired", "none") and not c["variant"]}
    pairs = list(dict.fromkeys(c["pair"] for c in cells))
    rows = ["| pair | oracle | holding still | " + " | ".join(TABLE1_METHODS.values()) + " |",
            "|---|---|---|" + "---|" * len(TABLE1_METHODS)]
    for pair in pairs:
        any_cell = next(c for (p, _), c in by.items() if p == pair)
        row = [pair, f"{any_cell['oracle']:.1f}", f"{any_cell['holding_still']:.1f}"]
        for method in TABLE1_METHODS:
            c = by.get((pair, method))
            if c is None:
                row.append("–")
                continue
            if method == "handmade":  # fixed maps: no seed
                row.append(f"{c['mean']:.1f}")
                continue
            text = f"{c['mean']:.1f} ± {c['std']:.1f} ({c['n_seeds']} seed{'s' if c['n_seeds'] > 1 else ''})"
            if c.get("success_rate") is not None:
                text += f", success {c['success_rate']:.0%}"
            if c.get("paper") is not None:  # a ratio only means something against a positive return
                text += f"; paper {c['paper']:g}" + (f", ×{c['ours_over_paper']:.2f}" if c["paper"] > 0 else "")
            row.append(text)
        rows.append("| " + " | ".join(row) + " |")
    return rows



def _table1_seeds(pair: str, bench: str = "table1") -> Callable[[], list[str]]:
    def table() -> list[str]:
        """One pair's Table I runs per seed (``results/bench/<bench>/results.json``): the reward-free run's mean return,
        the target-return run's in brackets."""
        cells = _bench_cells(bench)
        by = {(c["method"], c["criterion"]): c for c in cells if c["pair"] == pair and not c["variant"]}
        seeds = sorted({s for c in by.values() for s in c["seeds"]} | set(range(5)))
        rows = ["| method | " + " | ".join(f"seed {s}" for s in seeds) + " | reward-free: mean ± std (seeds) | target-return: mean ± std (seeds) |",
                "|---|" + "---|" * len(seeds) + "---|---|"]
        for method, label in TABLE1_METHODS.items():
            free = by.get((method, "none" if method == "handmade" else "unpaired"))
            oracle = by.get((method, "target-return"))
            if free is None and oracle is None:
                continue
            per = [{s: r for s, r in zip(c["seeds"], c["per_seed"])} if c else {} for c in (free, oracle)]
            row = [label]
            for s in seeds:
                text = f"{per[0][s]:.1f}" if s in per[0] else "·"
                row.append(text + (f" ({per[1][s]:.1f})" if s in per[1] else ""))
            for c in (free, oracle):
                row.append("–" if c is None else f"{c['mean']:.1f} ± {c['std']:.1f} ({c['n_seeds']})")
            rows.append("| " + " | ".join(row) + " |")
        return rows

    return table



#: The paper's Table III (HalfCheetah, ECC, by random-action trajectories per robot; target-return selection).
PAPER_TABLE3 = {1000: 1981, 2000: 2061, 5000: 2113, 10000: 2308, 20000: 2283}


def table3_table() -> list[str]:
    """Table III as far as it is made (``results/bench/table3/results.json``): per dataset size, each criterion's mean ± std
    over the seeds run, the per-seed returns, and the paper's number."""
    cells = _bench_cells("table3")
    sizes = sorted({int(c["variant"].split("=", 1)[1]) for c in cells})
    rows = ["| trajectories a robot | reward-free: per seed | mean ± std (seeds) | target-return: per seed | mean ± std (seeds) | paper (target-return) |",
            "|---|---|---|---|---|---|"]
    for n in sizes:
        row = [f"{n:,}"]
        for criterion in ("unpaired", "target-return"):
            c = next((c for c in cells if c["variant"] == f"data.episodes={n}" and c["criterion"] == criterion), None)
            if c is None:
                row += ["–", "–"]
                continue
            row += [" / ".join(f"{x:.1f} (s{s})" for s, x in zip(c["seeds"], c["per_seed"])), f"{c['mean']:.1f} ± {c['std']:.1f} ({c['n_seeds']})"]
        row.append(str(PAPER_TABLE3.get(n, "–")))
        rows.append("| " + " | ".join(row) + " |")
    return rows


TABLES = {"table1": table1_table, "table3": table3_table, "synthetic_rounds": synthetic_rounds_table, "rounds": rounds_table, "batched": batched_table, "dcc_minutes": _transfer_runs_table("dcc-minutes"), "pick_of_three": _transfer_runs_table("pick-of-three"), "ensembles": ensembles_table, "ensemble_picks": ensemble_picks_table, "discovery": discovery_table, "swimmer_discovery": swimmer_discovery_table, "runs": runs_table, "seeds": seeds_table, "headline": headline_table, "synthetic": synthetic_table,
          **{f"table1_seeds_{p.split('-')[0]}": _table1_seeds(p) for p in PAPER_ECC},
          **{f"arms_seeds_{p.split('-')[0]}": _table1_seeds(p, "arms") for p in ARM_PAIRS}}
FILES = [REPO / "README.md", RESULTS / "README.md", RESULTS / "rounds" / "README.md", RESULTS / "bench" / "README.md",
         RESULTS / "dcc-minutes" / "README.md", RESULTS / "ensembles" / "README.md",
         RESULTS / "pick-of-three" / "README.md"]
BLOCK = re.compile(r"(<!-- summarize:(\w+) -->\n)(.*?)(<!-- /summarize -->)", re.S)


def render(text: str) -> str:
    """``text`` with every marked table regenerated."""
    return BLOCK.sub(lambda m: m.group(1) + "\n".join(TABLES[m.group(2)]()) + "\n" + m.group(4), text)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the marked tables in README.md and results/README.md")
    mode.add_argument("--check", action="store_true", help="exit 1 if a marked table is out of date")
    args = parser.parse_args()
    if not (args.write or args.check):
        for name, table in TABLES.items():
            print(f"## {name}\n" + "\n".join(table()) + "\n")
        return 0
    stale = []
    for path in FILES:
        text = path.read_text()
        new = render(text)
        if new != text:
            stale.append(path)
            if args.write:
                path.write_text(new)
                print(f"wrote {path.relative_to(REPO)}")
    if args.check and stale:
        print("out of date (run python benchmarks/summarize.py --write): " + ", ".join(str(p.relative_to(REPO)) for p in stale))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
