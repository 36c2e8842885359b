"""Shipped source policies, found by env ID (like RL Zoo's pretrained agents).

Each ``MorphTransfer/<Name>-v0`` with a policy has ``<Name>-v0.zip`` (an SB3 model,
loadable with plain ``TD3.load`` once ``morphtransfer`` is installed) and
``<Name>-v0.json`` (how it was trained and what it returned) in this folder.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

ZOO_DIR = Path(__file__).resolve().parent


def _stem(env_id: str) -> str:
    return env_id.split("/")[-1]


def available() -> list[str]:
    """Env IDs that have a shipped policy (plus analytic ones such as the point mass)."""
    shipped = [f"MorphTransfer/{p.stem}" for p in sorted(ZOO_DIR.glob("*.zip"))]
    return sorted(shipped + list(_ANALYTIC))


def policy_info(env_id: str) -> dict[str, Any]:
    """The results file of a shipped policy (training steps, seed, returns, ...)."""
    path = ZOO_DIR / f"{_stem(env_id)}.json"
    if not path.exists():
        raise KeyError(f"no shipped policy for {env_id!r}; env ids with one: {', '.join(available())}")
    return json.loads(path.read_text())


def load_policy(env_id: str, device: str = "cpu") -> Any:
    """Load the shipped policy of ``env_id`` (an SB3 model, or an analytic controller).

    Raises:
        KeyError: naming the env ids that have a policy, if ``env_id`` has none.
    """
    if env_id in _ANALYTIC:
        return _ANALYTIC[env_id]()
    path = ZOO_DIR / f"{_stem(env_id)}.zip"
    if not path.exists():
        raise KeyError(f"no shipped policy for {env_id!r}; env ids with one: {', '.join(available())}")
    from morphtransfer.sources import ALGORITHMS

    algo = policy_info(env_id).get("algo", "td3")
    return ALGORITHMS[algo].load(path, device=device)


def load_policy_file(path: str | Path, algo: str = "td3", device: str = "cpu") -> Any:
    """Load an SB3 policy zip written by ``train-source`` (or any SB3 ``save``)."""
    from morphtransfer.sources import ALGORITHMS

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"policy file not found: {path}")
    if algo not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {algo!r}; known: {sorted(ALGORITHMS)}")
    return ALGORITHMS[algo].load(path, device=device)


def _point_mass_controller() -> Any:
    from morphtransfer_envs.synthetic import PointMassController

    return PointMassController()


#: Env IDs whose "policy" is a hand-written controller rather than a trained file.
_ANALYTIC = {"MorphTransfer/PointMass-v0": _point_mass_controller}
