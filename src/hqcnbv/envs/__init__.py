"""Gymnasium environments over the exploration loop (the ``gym`` extra:
``pip install 'hqcnbv[gym]'``); importing this package registers ``hqcnbv/Explore-v0``
(:class:`ExplorationGymEnv`), and :class:`PlannerPolicy` lets any registered planner act on it.
"""

from __future__ import annotations

try:
    import gymnasium  # noqa: F401
except ModuleNotFoundError as exc:  # pragma: no cover - depends on the installation
    raise ModuleNotFoundError(
        "hqcnbv.envs needs gymnasium: pip install 'hqcnbv[gym]'", name=exc.name) from None

from hqcnbv.envs.codes import (
    FREE_CODE,
    OCCUPIED_CODE,
    UNKNOWN_CODE,
    action_to_pose,
    decode_map,
    encode_map,
    pose_to_action,
)
from hqcnbv.envs.env import END_TERMINATING, END_TRUNCATING, ExplorationGymEnv
from hqcnbv.envs.options import RENDER_MODES, ExploreOptions
from hqcnbv.envs.policy import PlannerPolicy
from hqcnbv.envs.registration import ENV_ID, register_envs

register_envs()

__all__ = [
    "ENV_ID",
    "END_TERMINATING",
    "END_TRUNCATING",
    "FREE_CODE",
    "OCCUPIED_CODE",
    "RENDER_MODES",
    "UNKNOWN_CODE",
    "ExplorationGymEnv",
    "ExploreOptions",
    "PlannerPolicy",
    "action_to_pose",
    "decode_map",
    "encode_map",
    "pose_to_action",
    "register_envs",
]
