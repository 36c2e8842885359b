"""The registry of source/target morphology pairs, open to plugins.

Third-party packages add pairs through the entry-point group ``morphtransfer.pairs``::

    # their pyproject.toml
    [project.entry-points."morphtransfer.pairs"]
    my-pairs = "my_package.pairs:pairs"

where ``my_package.pairs.pairs`` is a :class:`Pair`, a list of them, or a callable
returning either. The callable is the place to register the plugin's Gymnasium IDs.
A plugin that fails to load is reported (a warning naming it, and
:func:`plugin_errors`) and the other pairs stay available.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Union

ENTRY_POINT_GROUP = "morphtransfer.pairs"


@dataclass(frozen=True)
class Pair:
    """A source robot and a target robot of one transfer problem.

    Attributes:
        name: registry key, e.g. ``"halfcheetah-3leg"``.
        source_id: Gymnasium ID of the source robot's env.
        target_id: Gymnasium ID of the target robot's env.
        source_coords: slice of the agent's 2D coordinates in a source observation.
        target_coords: the same in a target observation.
        config: name of the method config for this pair (``morphtransfer/configs``).
        description: one line for listings.
        handmade_state_index: the target observation entries the source robot also has, in
            source order, for the hand-made reference maps (G0(y) = y[index], H0 copies motors
            as ``action_prior`` says); ``None`` where the pair defines none.
    """

    name: str
    source_id: str
    target_id: str
    source_coords: slice = field(default_factory=lambda: slice(0, 2))
    target_coords: slice = field(default_factory=lambda: slice(0, 2))
    config: str = ""
    description: str = ""
    handmade_state_index: tuple[int, ...] | None = None


PairSource = Union[Pair, Iterable[Pair], Callable[[], Union[Pair, Iterable[Pair]]]]

_BUILTIN: dict[str, Pair] = {}
_PLUGINS: dict[str, Pair] | None = None
_PLUGIN_ERRORS: dict[str, str] = {}


def register_pair(pair: Pair) -> None:
    """Add a pair to the registry (a later pair with the same name replaces it)."""
    if not isinstance(pair, Pair):
        raise TypeError(f"expected a morphtransfer_envs.Pair, got {type(pair).__name__}")
    _BUILTIN[pair.name] = pair


def _as_pairs(obj: PairSource) -> list[Pair]:
    if callable(obj) and not isinstance(obj, Pair):
        obj = obj()
    pairs = [obj] if isinstance(obj, Pair) else list(obj)
    for pair in pairs:
        if not isinstance(pair, Pair):
            raise TypeError(f"expected Pair objects, got {type(pair).__name__}")
    return pairs


def _load_plugins() -> dict[str, Pair]:
    global _PLUGINS
    if _PLUGINS is None:
        _PLUGINS = {}
        for ep in entry_points(group=ENTRY_POINT_GROUP):
            try:
                for pair in _as_pairs(ep.load()):
                    _PLUGINS[pair.name] = pair
            except Exception as exc:  # a broken plugin must not hide the others
                message = f"{type(exc).__name__}: {exc}"
                _PLUGIN_ERRORS[ep.name] = message
                warnings.warn(f"morphtransfer pair plugin {ep.name!r} ({ep.value}) failed to load: {message}", stacklevel=3)
    return _PLUGINS


def reload_plugins() -> None:
    """Forget loaded plugins so that the next lookup scans the entry points again."""
    global _PLUGINS
    _PLUGINS = None
    _PLUGIN_ERRORS.clear()


def plugin_errors() -> dict[str, str]:
    """Entry-point name -> error, for every plugin that failed to load."""
    _load_plugins()
    return dict(_PLUGIN_ERRORS)


def _all_pairs() -> dict[str, Pair]:
    return {**_load_plugins(), **_BUILTIN}


def list_pairs() -> list[str]:
    """Names of every known pair, built-in and from plugins, sorted."""
    return sorted(_all_pairs())


def get_pair(name: str) -> Pair:
    """The pair called ``name``; a ``KeyError`` lists the known pairs otherwise."""
    pairs = _all_pairs()
    if name not in pairs:
        raise KeyError(f"unknown morphology pair {name!r}; known pairs: {', '.join(sorted(pairs))}")
    return pairs[name]
