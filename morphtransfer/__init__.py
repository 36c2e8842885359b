"""morphtransfer: transfer a trained robot policy to a robot with a different body.

Learns state maps F: X->Y, G: Y->X and action maps H: (x, a)->u, P: (y, u)->a from
unpaired random-action data of two robots with effect cycle-consistency, then lets
any source policy act in the target robot::

    import gymnasium as gym
    import morphtransfer

    maps, report = morphtransfer.fit("MorphTransfer/HalfCheetah-v0", "MorphTransfer/HalfCheetah3Leg-v0",
                                     config="halfcheetah-3leg", policy=source_policy)
    env = morphtransfer.CrossDomainTransferWrapper(gym.make("MorphTransfer/HalfCheetah3Leg-v0"), maps)
    obs, info = env.reset(seed=0)
    action, _ = source_policy.predict(obs)

Each robot can be given as a registered env ID, an env instance, an env factory, a
``Transitions`` dataset or a Minari dataset (:mod:`morphtransfer.domains`).
"""

from morphtransfer.config import ActionPriorConfig, TransferConfig, load_transfer_config
from morphtransfer.data import DatasetError, Transitions, collect
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.maps import (
    CheckpointError,
    EnsembleMaps,
    FunctionMaps,
    Maps,
    TransferMaps,
    fit,
    fit_members,
    fit_seeds,
    load_maps,
    pick_by_realism,
)
from morphtransfer.methods import METHODS, get_method
from morphtransfer.training import FitReport, TrainingDivergedError
from morphtransfer.wrapper import CrossDomainTransferWrapper

__version__ = "0.2.0"

__all__ = [
    "ActionPriorConfig",
    "CheckpointError",
    "CrossDomainTransferWrapper",
    "DatasetError",
    "EnsembleMaps",
    "FitReport",
    "FunctionMaps",
    "METHODS",
    "Maps",
    "TrainingDivergedError",
    "TransferConfig",
    "TransferMaps",
    "Transitions",
    "collect",
    "evaluate_transfer",
    "fit",
    "fit_members",
    "fit_seeds",
    "get_method",
    "load_maps",
    "load_transfer_config",
    "pick_by_realism",
]
