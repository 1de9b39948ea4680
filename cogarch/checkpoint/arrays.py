"""The arrays of a checkpoint's ``.npz`` archive, each judged by its header before it is read.

Each member's npy header declares its dtype and shape. Before a member is decompressed
past that header, the size it declares is held to what is left of the archive's limit
and to the size its zip entry holds, and a member no ``{"$array": key}`` reference names
is refused unread: a header claiming 10^12 elements, or a gigabyte of zeros that nothing
uses, costs nothing. Members are read with ``allow_pickle=False``: numbers only, finite.
"""

from __future__ import annotations

import io
import math
import zipfile
import zlib
from collections.abc import Collection
from typing import IO

import numpy as np

from cogarch.core.errors import CheckpointError
from cogarch.core.inputs import MIB, size_text

__all__ = ["ARRAYS_LIMIT", "load_arrays"]

ARRAYS_LIMIT = 256 * MIB
"""Array data one archive may declare in all (a 200-iteration run's ``arrays.npz`` holds
about 1 MB of it: maps, the random stream's blocks, the replay's map copies)."""

_DAMAGED = (zipfile.BadZipFile, ValueError, OSError, EOFError, RuntimeError, zlib.error)
"""What a damaged archive raises from zipfile, zlib or numpy (RuntimeError: an encrypted
member, NotImplementedError: an unknown compression method)."""


def _members(where: str, archive: zipfile.ZipFile) -> dict[str, zipfile.ZipInfo]:
    """The archive's members by array key (``key.npy``); another name or a repeat is refused."""
    out: dict[str, zipfile.ZipInfo] = {}
    for info in archive.infolist():
        if not info.filename.endswith(".npy"):
            raise CheckpointError(f"{where}: member {info.filename!r} is not an .npy array")
        key = info.filename.removesuffix(".npy")
        if key in out:
            raise CheckpointError(f"{where}: array {key!r} is in the archive twice")
        out[key] = info
    return out


def _header(where: str, key: str, fh: IO[bytes]) -> tuple[np.dtype, tuple[int, ...]]:
    """The dtype and shape an npy member declares (only its header is read)."""
    version = np.lib.format.read_magic(fh)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(fh)
    elif version == (2, 0):
        shape, _, dtype = np.lib.format.read_array_header_2_0(fh)
    else:
        raise CheckpointError(f"{where}: array {key!r} is in npy format {version}, not 1.0 or 2.0")
    if dtype.hasobject:
        raise CheckpointError(
            f"{where}: array {key!r} holds pickled Python objects (refused: loading them could "
            "run code)"
        )
    if dtype.kind not in "fiu":
        raise CheckpointError(f"{where}: array {key!r} has dtype {dtype}, not numbers")
    if any(n < 0 for n in shape):
        raise CheckpointError(f"{where}: array {key!r} declares a negative shape {shape}")
    return dtype, shape


def _check_sizes(where: str, archive: zipfile.ZipFile,
                 members: dict[str, zipfile.ZipInfo]) -> None:
    """Each member's declared size fits the archive's limit and its zip entry's size."""
    total = 0
    for key, info in members.items():
        with archive.open(info) as fh:
            dtype, shape = _header(where, key, fh)
            start = fh.tell()
        nbytes = math.prod(shape) * dtype.itemsize
        total += nbytes
        if total > ARRAYS_LIMIT:
            so_far = f", {total:,} with the arrays before it" if total != nbytes else ""
            raise CheckpointError(
                f"{where}: array {key!r} declares shape {shape} of {dtype} ({nbytes:,} bytes"
                f"{so_far}), beyond the limit of {size_text(ARRAYS_LIMIT)} of arrays in one "
                "archive"
            )
        if start + nbytes != info.file_size:
            raise CheckpointError(
                f"{where}: array {key!r} declares shape {shape} of {dtype} ({nbytes:,} bytes) "
                f"but holds {info.file_size - start:,} bytes (damaged)"
            )


def load_arrays(where: str, data: bytes, referred: Collection[str] | None) -> dict[str, np.ndarray]:
    """The float arrays of one ``.npz`` (``where`` names it in errors), every check passed.

    ``referred``: the keys the checkpoint's JSON refers to (None: every member is used,
    as the body's state is).
    """
    if not data.startswith((b"PK\x03\x04", b"PK\x05\x06")):  # a zip, or an empty one
        raise CheckpointError(f"{where}: not an .npz archive (damaged or not a checkpoint)")
    out = {}
    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = _members(where, archive)
            unused = sorted(set(members) - set(referred)) if referred is not None else []
            if unused:
                more = f" and {len(unused) - 1} more" if len(unused) > 1 else ""
                raise CheckpointError(
                    f"{where}: array {unused[0]!r}{more} is referred to by nothing (refused unread)"
                )
            _check_sizes(where, archive, members)
            for key, info in members.items():
                with archive.open(info) as fh:
                    arr = np.lib.format.read_array(fh, allow_pickle=False)
                if not np.isfinite(arr).all():
                    raise CheckpointError(f"{where}: array {key!r} holds NaN or infinite values")
                out[key] = arr.astype(float)
    except CheckpointError:
        raise
    except _DAMAGED as exc:
        raise CheckpointError(f"{where}: damaged .npz archive ({exc})") from None
    return out
