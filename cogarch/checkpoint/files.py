"""A checkpoint folder on disk: written atomically, read back only after every check.

Files: ``manifest.json`` (format, versions, agent file, seed, random stream, runner,
task, and the sha256 of the others), ``agent.json`` (the levels' state),
``maps.json`` (every prototype map as networkx node-link data), ``observers.json``
(the state of the observers that give one: the replay's recording), ``arrays.npz``
(map vectors, the random stream's blocks, the replay's map copies and fields) and
``body.npz`` (the body's state). Format 1 (before ``observers.json``) is still read. Arrays
are referred to from the JSON files as ``{"$array": key}``, maps as ``{"$map": name}``.
JSON is read with NaN and infinities refused and ``.npz`` with ``allow_pickle=False``:
reading a checkpoint never runs code from it.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import shutil
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.checkpoint.upgrade import upgrade_agent
from cogarch.errors import CheckpointError
from cogarch.rundir import OutputError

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

    ``observers`` is empty for a format 1 checkpoint (its observers start afresh).
    """

    folder: Path
    manifest: dict[str, Any]
    agent: dict[str, Any]
    body: dict[str, np.ndarray]
    observers: dict[str, Any]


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
    """The checkpoint in a run folder: ``checkpoint/``, or the previous one if a write was cut."""
    for name in ("checkpoint", OLD):
        if (folder / name / "manifest.json").is_file():
            return folder / name
    return None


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


def _arrays(folder: Path, name: str, data: bytes) -> dict[str, np.ndarray]:
    """The float arrays of one ``.npz``, loaded with ``allow_pickle=False``, all finite."""
    where = f"checkpoint {folder / name}"
    if not data.startswith((b"PK\x03\x04", b"PK\x05\x06")):  # a zip, or an empty one
        raise CheckpointError(f"{where}: not an .npz archive (damaged or not a checkpoint)")
    out = {}
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            for key in npz.files:
                try:
                    arr = npz[key]
                except ValueError as exc:
                    if "pickle" in str(exc):
                        raise CheckpointError(
                            f"{where}: array {key!r} holds pickled Python objects (refused: "
                            "loading them could run code)"
                        ) from None
                    raise
                if arr.dtype.kind not in "fiu":
                    raise CheckpointError(
                        f"{where}: array {key!r} has dtype {arr.dtype}, not numbers"
                    )
                if not np.isfinite(arr).all():
                    raise CheckpointError(f"{where}: array {key!r} holds NaN or infinite values")
                out[key] = arr.astype(float)
    except CheckpointError:
        raise
    except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
        raise CheckpointError(f"{where}: damaged .npz archive ({exc})") from None
    return out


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

    Checked in turn: the manifest (JSON, format version, file list), every file's
    sha256, strict JSON and pickle-free finite arrays, references and map shapes.
    """
    path = folder / "manifest.json"
    try:
        manifest = _text(folder, "manifest.json", path.read_bytes())
    except OSError as exc:
        raise CheckpointError(f"checkpoint {path}: cannot read: {exc.strerror or exc}") from None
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
    data = {}
    for name in names:
        try:
            data[name] = (folder / name).read_bytes()
        except OSError as exc:
            raise CheckpointError(
                f"checkpoint {folder / name}: cannot read: {exc.strerror or exc}"
            ) from None
        if hashlib.sha256(data[name]).hexdigest() != hashes[name]:
            state = "empty" if not data[name] else f"{len(data[name])} bytes"
            raise CheckpointError(
                f"checkpoint {folder / name}: sha256 does not match the manifest ({state}: "
                "damaged, truncated or changed)"
            )
    arrays = _arrays(folder, "arrays.npz", data["arrays.npz"])
    body = _arrays(folder, "body.npz", data["body.npz"])
    maps = _text(folder, "maps.json", data["maps.json"])
    agent = _text(folder, "agent.json", data["agent.json"])
    observers = _text(folder, "observers.json", data["observers.json"]) if version >= 2 else {}
    if not isinstance(observers, dict):
        raise CheckpointError(f"checkpoint {folder / 'observers.json'}: expected a JSON table")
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
                      resolve(observers, "observers", resolved_maps, arrays))


def copy(source: Path, target: Path) -> None:
    """Copy a checked checkpoint folder to ``target`` the same atomic way :func:`write` does."""
    tmp = target.parent / f".checkpoint.tmp-{os.getpid()}"
    try:
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(source, tmp)
        for path in sorted(tmp.iterdir()):
            with open(path, "rb+") as fh:
                os.fsync(fh.fileno())
        _fsync_dir(tmp)
        with contextlib.suppress(FileNotFoundError):
            shutil.rmtree(target)
        os.rename(tmp, target)
        _fsync_dir(target.parent)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise OutputError(
            f"checkpoint {target}: cannot write: {exc.strerror or exc}", exc.errno
        ) from None
