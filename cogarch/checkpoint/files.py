"""A checkpoint folder on disk: written atomically, read back only after every check.

Files: ``manifest.json`` (format, versions, agent file, seed, random stream, runner,
task, and the sha256 of the others), ``agent.json`` (the levels' state),
``maps.json`` (every prototype map as networkx node-link data), ``observers.json``
(the state of the observers that give one: the replay's recording), ``arrays.npz``
(map vectors, the random stream's blocks, the replay's map copies and fields) and
``body.npz`` (the body's state). Format 1 (before ``observers.json``) is still read. Arrays
are referred to from the JSON files as ``{"$array": key}``, maps as ``{"$map": name}``.
Each file is read only if it is a regular file within its size limit
(:mod:`cogarch.core.inputs`), JSON with NaN and infinities refused, and ``.npz`` members
judged by their headers (:mod:`cogarch.checkpoint.arrays`): reading a checkpoint never
blocks, never runs code from it and never takes more memory than its limits allow.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.checkpoint.arrays import load_arrays
from cogarch.checkpoint.upgrade import upgrade_agent
from cogarch.compose.rundir import OutputError
from cogarch.core.errors import CheckpointError
from cogarch.core.inputs import CHECKPOINT_FILE_LIMIT, read_input

__all__ = [
    "FORMAT_VERSION", "DATA_FILES", "Checkpoint", "copy", "data_files", "encode", "find", "read",
    "resolve", "write",
]

FORMAT_VERSION = 3
"""Version of the checkpoint format this cogarch writes and the newest it reads.

Format 3 saves the agent as a stack of levels by name; 2 added the observers' state."""

DATA_FILES = ("agent.json", "maps.json", "observers.json", "arrays.npz", "body.npz")
"""Every file of a checkpoint besides ``manifest.json``."""


def data_files(version: int) -> tuple[str, ...]:
    """The files besides ``manifest.json`` of a checkpoint of format ``version``."""
    return DATA_FILES if version >= 2 else tuple(n for n in DATA_FILES if n != "observers.json")


OLD = ".checkpoint.old"
"""Where the previous checkpoint waits while a new one is renamed into place."""


@dataclass(frozen=True)
class Checkpoint:
    """A checked checkpoint: the manifest, agent and observer state with arrays and maps in place.

    ``observers`` is empty for a format 1 checkpoint (its observers start afresh);
    ``files`` holds the bytes of every file as read and checked, for :func:`copy`.
    """

    folder: Path
    manifest: dict[str, Any]
    agent: dict[str, Any]
    body: dict[str, np.ndarray]
    observers: dict[str, Any]
    files: dict[str, bytes] = field(default_factory=dict, repr=False)


def encode(tree: Any, path: str, maps: dict[str, Any], arrays: dict[str, np.ndarray]) -> Any:
    """``tree`` with arrays moved into ``arrays`` and prototype maps into ``maps`` (by name)."""
    if isinstance(tree, np.ndarray):
        arrays[path] = tree
        return {"$array": path}
    if isinstance(tree, dict):
        if "node_link" in tree and isinstance(tree.get("name"), str):
            name = tree["name"]
            maps[name] = {k: encode(v, f"maps/{name}/{k}", maps, arrays) for k, v in tree.items()}
            return {"$map": name}
        return {k: encode(v, f"{path}/{k}", maps, arrays) for k, v in tree.items()}
    if isinstance(tree, list | tuple):
        return [encode(v, f"{path}/{i}", maps, arrays) for i, v in enumerate(tree)]
    return tree


def _json(data: Any, indent: int | None = 1) -> bytes:
    return (json.dumps(data, indent=indent, allow_nan=False) + "\n").encode("utf-8")


def _npz(arrays: dict[str, np.ndarray]) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)  # type: ignore[arg-type]  # numpy's stub types allow_pickle first
    return buf.getvalue()


def write(target: Path, manifest: dict[str, Any], agent: Any, body: dict[str, np.ndarray],
          observers: dict[str, Any]) -> None:
    """Write a checkpoint into ``target`` atomically; the previous one stays until it is whole.

    The files go into a temporary folder beside ``target``, each fsynced, then the old
    checkpoint is moved to ``.checkpoint.old``, the new one renamed into place and the
    old one removed. A failure leaves the previous checkpoint readable (:func:`find`).
    """
    maps: dict[str, Any] = {}
    arrays: dict[str, np.ndarray] = {}
    parts = {k: encode(manifest[k], k, maps, arrays) for k in ("random", "runner", "task")}
    files = {"agent.json": _json(encode(agent, "agent", maps, arrays))}
    # thousands of replay samples: compact, as indenting them would double the write time
    files["observers.json"] = _json(encode(observers, "observers", maps, arrays), indent=None)
    files["maps.json"] = _json(maps)
    files["arrays.npz"] = _npz(arrays)
    files["body.npz"] = _npz(body)
    hashes = {name: hashlib.sha256(data).hexdigest() for name, data in files.items()}
    files["manifest.json"] = _json({**manifest, **parts, "files": hashes})
    _put(target, files)


def _put(target: Path, files: dict[str, bytes]) -> None:
    """Write ``files`` as the folder ``target``, atomically, as :func:`write` describes."""
    tmp = target.parent / f".checkpoint.tmp-{os.getpid()}"
    old = target.parent / OLD
    try:
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        for name, data in files.items():
            with open(tmp / name, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        _fsync_dir(tmp)
        if target.exists():
            shutil.rmtree(old, ignore_errors=True)
            os.rename(target, old)
        os.rename(tmp, target)
        _fsync_dir(target.parent)
        shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(
            f"checkpoint {target}: cannot write: {exc.strerror or exc}", exc.errno
        ) from None


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def find(folder: Path) -> Path | None:
    """The checkpoint in a run folder: ``checkpoint/``, or the previous one if a write was cut.

    A manifest that is there but no regular file (a named pipe, a broken link) is found,
    so that :func:`read` names what is wrong with it.
    """
    for name in ("checkpoint", OLD):
        if os.path.lexists(folder / name / "manifest.json"):
            return folder / name
    return None


def _file(folder: Path, name: str) -> bytes:
    """The bytes of one checkpoint file: a regular file within its limit."""
    path = folder / name
    return read_input(path, CHECKPOINT_FILE_LIMIT,
                      lambda why: CheckpointError(f"checkpoint {path}: cannot read: {why}"))


def _text(folder: Path, name: str, data: bytes) -> Any:
    """Strict JSON of one checkpoint file: no NaN, no infinities."""
    where = f"checkpoint {folder / name}"
    if not data:
        raise CheckpointError(f"{where}: empty file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise CheckpointError(f"{where}: not UTF-8 text (damaged or not a checkpoint)") from None

    def refuse(constant: str) -> Any:
        raise CheckpointError(f"{where}: holds a {constant} value (NaN or infinite state)")

    try:
        return json.loads(text, parse_constant=refuse)
    except json.JSONDecodeError as exc:
        raise CheckpointError(
            f"{where}: not valid JSON, truncated or damaged ({exc.msg} at line {exc.lineno})"
        ) from None
    except RecursionError:
        raise CheckpointError(f"{where}: nested too deeply to be a checkpoint") from None
    except CheckpointError:
        raise
    except ValueError as exc:  # e.g. an integer beyond Python's digit limit
        raise CheckpointError(f"{where}: not valid JSON ({exc})") from None


def _references(tree: Any) -> set[str]:
    """The array keys ``tree`` refers to with ``{"$array": key}``."""
    if isinstance(tree, dict):
        if set(tree) == {"$array"} and isinstance(tree["$array"], str):
            return {tree["$array"]}
        return set().union(*map(_references, tree.values()))
    if isinstance(tree, list):
        return set().union(*map(_references, tree))
    return set()


def resolve(tree: Any, where: str, maps: dict[str, Any], arrays: dict[str, np.ndarray]) -> Any:
    """Put arrays and maps back where :func:`encode` left references."""
    if isinstance(tree, dict):
        if set(tree) == {"$array"}:
            if tree["$array"] not in arrays:
                raise CheckpointError(f"checkpoint {where}: array {tree['$array']!r} is missing")
            return arrays[tree["$array"]]
        if set(tree) == {"$map"}:
            if tree["$map"] not in maps:
                raise CheckpointError(f"checkpoint {where}: map {tree['$map']!r} is missing")
            return maps[tree["$map"]]  # already resolved
        return {k: resolve(v, f"{where}.{k}", maps, arrays) for k, v in tree.items()}
    if isinstance(tree, list):
        return [resolve(v, f"{where}[{i}]", maps, arrays) for i, v in enumerate(tree)]
    return tree


def _check_maps(maps: Any) -> None:
    """Each map's vector and origin arrays have one row per node id and ``dim`` columns."""
    if not isinstance(maps, dict):
        raise CheckpointError("checkpoint maps.json: expected a table of maps by name")
    for name, m in maps.items():
        ids, dim = (m.get("ids"), m.get("dim")) if isinstance(m, dict) else (None, None)
        if not isinstance(ids, list) or not isinstance(dim, int) or isinstance(dim, bool):
            raise CheckpointError(f"checkpoint maps.{name}: expected node ids and a dimension")
        for key in ("vectors", "origins"):
            arr = m.get(key)
            if isinstance(arr, np.ndarray) and arr.shape != (len(ids), dim):
                raise CheckpointError(
                    f"checkpoint maps.{name}.{key}: shape {arr.shape} does not match "
                    f"{len(ids)} nodes of dimension {dim}"
                )


def read(folder: Path) -> Checkpoint:
    """Read and check the checkpoint in ``folder``; any fault is a one-line CheckpointError.

    Checked in turn: each file a regular file within its limit, the manifest (JSON,
    format version, file list), every file's sha256, strict JSON, each array's header
    (referred to, within the limits) then its values (finite numbers), references and
    map shapes.
    """
    path = folder / "manifest.json"
    data = {"manifest.json": _file(folder, "manifest.json")}
    manifest = _text(folder, "manifest.json", data["manifest.json"])
    if not isinstance(manifest, dict):
        raise CheckpointError(f"checkpoint {path}: expected a JSON table")
    version = manifest.get("format")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise CheckpointError(f"checkpoint {path}: no format version (got {version!r})")
    if version > FORMAT_VERSION:
        raise CheckpointError(
            f"checkpoint {path}: format version {version} is newer than this cogarch reads "
            f"({FORMAT_VERSION}): resume it with the cogarch that wrote it "
            f"({manifest.get('cogarch', 'unknown')})"
        )
    hashes = manifest.get("files")
    names = data_files(version)
    if not isinstance(hashes, dict) or set(hashes) != set(names):
        listed = sorted(hashes) if isinstance(hashes, dict) else hashes
        raise CheckpointError(f"checkpoint {path}: files lists {listed!r}, not {list(names)}")
    for name in names:
        data[name] = _file(folder, name)
        if hashlib.sha256(data[name]).hexdigest() != hashes[name]:
            state = "empty" if not data[name] else f"{len(data[name])} bytes"
            raise CheckpointError(
                f"checkpoint {folder / name}: sha256 does not match the manifest ({state}: "
                "damaged, truncated or changed)"
            )
    maps = _text(folder, "maps.json", data["maps.json"])
    agent = _text(folder, "agent.json", data["agent.json"])
    observers = _text(folder, "observers.json", data["observers.json"]) if version >= 2 else {}
    if not isinstance(observers, dict):
        raise CheckpointError(f"checkpoint {folder / 'observers.json'}: expected a JSON table")
    parts = [manifest.get(k) for k in ("random", "runner", "task")]
    referred = _references([maps, agent, observers, *parts])
    arrays = load_arrays(f"checkpoint {folder / 'arrays.npz'}", data["arrays.npz"], referred)
    body = load_arrays(f"checkpoint {folder / 'body.npz'}", data["body.npz"], None)
    resolved_maps = {}
    if isinstance(maps, dict):
        resolved_maps = {n: resolve(m, f"maps.{n}", {}, arrays) for n, m in maps.items()}
    _check_maps(maps if not isinstance(maps, dict) else resolved_maps)
    manifest = {
        k: resolve(v, k, resolved_maps, arrays) if k in ("random", "runner", "task") else v
        for k, v in manifest.items()
    }
    agent = resolve(agent, "agent", resolved_maps, arrays)
    if version < 3:
        agent = upgrade_agent(agent, "agent")
    return Checkpoint(folder, manifest, agent, body,
                      resolve(observers, "observers", resolved_maps, arrays), data)


def copy(checkpoint: Checkpoint, target: Path) -> None:
    """Write the files of a checked checkpoint, as they were read, to ``target`` atomically."""
    _put(target, checkpoint.files)
