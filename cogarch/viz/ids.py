"""Object ids of meshcat commands made to reveal nothing and to repeat for the same scene.

meshcat gives every geometry, material and texture a uuid1 id (the host's MAC address
and a timestamp); the live window and the offline page both send commands through
:func:`anonymise_ids` first.
"""

from __future__ import annotations

import uuid
from typing import Any

__all__ = ["anonymise_ids"]


def anonymise_ids(command: dict[str, Any]) -> dict[str, Any]:
    """Replace a lowered set_object command's object ids (meshcat's uuid1: MAC and time).

    Each id becomes a name-based uuid5 of the command's path and the id's rank in
    the command, so the ids reveal nothing and one scene always gets the same ids.
    The command is changed in place and returned.
    """
    ids: dict[str, str] = {}

    def collect(value: Any) -> None:
        if isinstance(value, dict):
            if isinstance(value.get("uuid"), str) and value["uuid"] not in ids:
                ids[value["uuid"]] = str(uuid.uuid5(uuid.NAMESPACE_URL,
                                                    f"cogarch:{command['path']}#{len(ids)}"))
            for v in value.values():
                collect(v)
        elif isinstance(value, list):
            for v in value:
                collect(v)

    def rename(value: Any) -> Any:
        if isinstance(value, dict):
            return {k: rename(v) for k, v in value.items()}
        if isinstance(value, list):
            return [rename(v) for v in value]
        return ids.get(value, value) if isinstance(value, str) else value

    collect(command["object"])
    command["object"] = rename(command["object"])
    return command
