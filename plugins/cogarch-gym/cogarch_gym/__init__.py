"""cogarch-gym: cogarch worlds as gymnasium environments, gymnasium environments as cogarch worlds.

Importing the package registers the gymnasium ids ``cogarch/ThesisArena-v0`` (kinematic
body) and ``cogarch/ThesisArenaDart-v0`` (DART body); ``gymnasium.make`` passes its keyword
arguments on to :class:`cogarch_gym.arena_env.ArenaEnv`.
"""

from __future__ import annotations

import gymnasium

__all__ = ["ENV_IDS"]
__version__ = "0.1.0"

ENV_IDS = {"cogarch/ThesisArena-v0": "kinematic", "cogarch/ThesisArenaDart-v0": "dart"}
"""The registered gymnasium ids and the cogarch body each one drives."""

for _id, _body in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id, entry_point="cogarch_gym.arena_env:ArenaEnv", kwargs={"body": _body}
        )
