"""Shared fixtures: small, fast versions of the synthetic pair (helpers live in tests/helpers.py)."""

from __future__ import annotations

import os

import gymnasium as gym
import pytest
import torch

from morphtransfer import CrossDomainTransferWrapper, collect
from tests.helpers import SOURCE_ID, TARGET_ID, tiny_config

if os.environ.get("PYTEST_XDIST_WORKER_COUNT"):
    # pytest -n N: the workers share the cores, so each gets its share of torch threads
    torch.set_num_threads(max(1, (os.cpu_count() or 1) // int(os.environ["PYTEST_XDIST_WORKER_COUNT"])))


@pytest.fixture(scope="session")
def synthetic_data():
    cfg = tiny_config()
    source = collect(SOURCE_ID, cfg.data.episodes, seed=0, progress=False)
    target = collect(TARGET_ID, cfg.data.episodes, seed=10_000, progress=False)
    return source, target


@pytest.fixture(scope="session")
def fitted(synthetic_data):
    """A wrapper fitted with ECC on the tiny synthetic config (the fit-in-one-call path)."""
    torch.set_num_threads(1)
    source, target = synthetic_data
    wrapper = CrossDomainTransferWrapper(gym.make(TARGET_ID), gym.make(SOURCE_ID), method="ecc", config=tiny_config(), seed=0)
    return wrapper.fit(source, target, progress=False)
