"""The motor table's older keys, read into the component tables that took them over.

Five keys of ``[levels.motor]`` (``toward``, ``settle``, ``follow_within``, ``hold_within``
with ``hold_for``, ``search_within``) patched one cause, wheels that lag the command: they
are the ``follow`` lag's parameters now (``[levels.motor.lag]``). ``gain = "..."`` with the
``[levels.motor.advantage]`` table is the ``[levels.motor.gain]`` component. Each older
form still works, with a warning naming the new one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cogarch.core.deprecation import deprecated
from cogarch.core.errors import ConfigError, shown
from cogarch.levels.lag import THESIS
from cogarch.model.advantage import AdvantageParams

__all__ = ["LAG_KEYS", "older_motor_keys"]

LAG_KEYS = ("toward", "settle", "follow_within", "hold_within", "hold_for", "search_within")
"""The older motor keys that are the ``follow`` lag's parameters."""


def older_motor_keys(data: dict[str, Any], path: str) -> dict[str, Any]:
    """``data`` (a motor table) with its older keys moved into ``lag`` and ``gain`` tables."""
    _lag(data, path)
    _gain(data, path)
    return data


def _lag(data: dict[str, Any], path: str) -> None:
    old = {key: data.pop(key) for key in LAG_KEYS if key in data}
    if not old:
        return
    lag = data.get("lag")
    if lag is not None and not isinstance(lag, Mapping):
        return  # the component reader refuses it, naming the table
    table = dict(lag or {})
    if table.get("kind", "thesis") == "thesis":  # the thesis's points, but these
        table = {**THESIS.to_dict(), **table, "kind": "follow"}
    table.update(old)
    data["lag"] = table
    written = ", ".join(f"{k} = {v!r}" for k, v in old.items())
    deprecated(f"{path}: {', '.join(old)} are read as [{path}.lag] parameters: write "
               f'[{path}.lag] kind = "{table["kind"]}", {written}')


def _gain(data: dict[str, Any], path: str) -> None:
    gain, advantage = data.get("gain"), data.pop("advantage", None)
    if isinstance(gain, str):
        deprecated(f"{path}.gain = {gain!r} is read as [{path}.gain] kind = {gain!r}: write that")
        gain = data["gain"] = {"kind": gain}
    if advantage is None:
        return
    if not isinstance(advantage, Mapping):
        raise ConfigError(f"{path}.advantage: must be a table of parameters (got "
                          f"{shown(advantage)})")
    table = dict(gain) if isinstance(gain, Mapping) else {}
    if table.get("kind", "thesis") != "advantage":
        AdvantageParams.from_mapping(advantage, f"{path}.advantage")  # checked, as ever; unread
        deprecated(f"[{path}.advantage] is read only by [{path}.gain] kind = \"advantage\", "
                   f"which holds its parameters now")
        return
    deprecated(f"[{path}.advantage] is read as the parameters of [{path}.gain] kind = "
               '"advantage": write them there')
    data["gain"] = {**table, **advantage}
