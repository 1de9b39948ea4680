"""An agent file as the run reads it: its extends followed and every parameter written out."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import tomli_w

from cogarch.compose.config import AgentConfig, load_config

__all__ = ["resolved_document", "resolved_text"]


def resolved_document(config: AgentConfig) -> dict[str, Any]:
    """The whole agent document of ``config``: every table, every parameter, defaults filled."""
    doc: dict[str, Any] = {
        "run": config.run.to_dict(),
        "body": {"kind": config.body, config.body: dict(config.body_params)},
        "world": config.world.to_dict(),
        "levels": {spec.name: spec.to_dict() for spec in config.levels},
    }
    if config.sensor_offset:
        doc["body"]["sensor_offset"] = config.sensor_offset
    if config.sensors:
        doc["body"]["sensors"] = [spec.to_dict() for spec in config.sensors]
    if config.observers:
        doc["observers"] = [{"kind": o.kind, **o.params.to_dict()} for o in config.observers]
    return doc


def resolved_text(path: str | Path | None, as_json: bool = False) -> str:
    """The resolved document of the agent file at ``path`` (None: the default), as TOML or JSON."""
    config = load_config(path)
    doc = resolved_document(config)
    if as_json:
        return json.dumps(doc, indent=2) + "\n"
    return f"# {config.source}, resolved\n" + tomli_w.dumps(doc)
