"""Registering ``hqcnbv/Explore-v0`` with Gymnasium; this module imports nothing but Gymnasium's
registry, as it may run while Gymnasium itself is being imported.
"""

from __future__ import annotations

__all__ = ["ENV_ID", "ENTRY_POINT", "register_envs"]

ENV_ID = "hqcnbv/Explore-v0"
"""The environment's Gymnasium id."""
ENTRY_POINT = "hqcnbv.envs.env:ExplorationGymEnv"
"""Where Gymnasium finds the environment's class (imported on ``make``)."""


def register_envs() -> None:
    """Register :data:`ENV_ID` (a no-op if it is registered already).

    No ``max_episode_steps``: the environment truncates at its own view budget.

    Notes
    -----
    Gymnasium 0.26 to 0.29 call the functions of the ``gymnasium.envs`` entry-point group when
    they are imported; the package declares this function there (``pyproject.toml``), so
    ``gymnasium.make("hqcnbv/Explore-v0")`` works without importing hqcnbv. Gymnasium 1.0 removed
    that plugin system: there the environment is registered by importing :mod:`hqcnbv.envs`
    (``gymnasium.make("hqcnbv.envs:hqcnbv/Explore-v0")`` imports it for you).
    """
    from gymnasium.envs.registration import register, registry

    if ENV_ID not in registry:
        register(id=ENV_ID, entry_point=ENTRY_POINT)
