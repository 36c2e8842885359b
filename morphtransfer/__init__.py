"""morphtransfer: transfer a trained robot policy to a robot with a different body.

Learns state maps F: X->Y, G: Y->X and action maps H: (x, a)->u, P: (y, u)->a from
unpaired random-action data of two robots with effect cycle-consistency, then lets
any source policy act in the target robot::

    import gymnasium as gym
    import morphtransfer_envs
    from morphtransfer import CrossDomainTransferWrapper

    env = CrossDomainTransferWrapper(gym.make("MorphTransfer/HalfCheetah3Leg-v0"),
                                     "MorphTransfer/HalfCheetah-v0", config="halfcheetah-3leg").fit()
    obs, info = env.reset(seed=0)
    action, _ = source_policy.predict(obs)
"""

from morphtransfer.config import TransferConfig, load_transfer_config
from morphtransfer.data import Transitions, collect
from morphtransfer.evaluation import evaluate_transfer
from morphtransfer.methods import METHODS, get_method
from morphtransfer.training import TrainingDivergedError
from morphtransfer.wrapper import CheckpointError, CrossDomainTransferWrapper

__version__ = "0.1.0"

__all__ = [
    "CheckpointError",
    "CrossDomainTransferWrapper",
    "METHODS",
    "TrainingDivergedError",
    "TransferConfig",
    "Transitions",
    "collect",
    "evaluate_transfer",
    "get_method",
    "load_transfer_config",
]
