"""``results.csv`` of a sweep: one row per run, rewritten atomically as each run finishes.

Rows already in the file are kept (and their runs skipped when the sweep is run again);
cells are read back as numbers, booleans or text, so a reloaded row equals the one written.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from cogarch.compose.session import write_atomic
from cogarch.core.errors import ConfigError
from cogarch.core.inputs import RESULTS_LIMIT, read_input

__all__ = ["FIRST_COLUMNS", "ResultsFile"]

FIRST_COLUMNS = ("run", "seed", "status", "error", "worker", "agent", "body", "iterations")
"""Columns every row has, after which come the point's parameters and the figures."""


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _parse(text: str) -> Any:
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


class ResultsFile:
    """The rows of ``path`` (empty if it does not exist yet), keyed by their ``run`` id."""

    def __init__(self, path: Path, keys: Sequence[str]) -> None:
        self.path = path
        self.keys = list(keys)
        self.rows: dict[str, dict[str, Any]] = {}
        if path.exists():
            self._load()

    def _load(self) -> None:
        data = read_input(self.path, RESULTS_LIMIT, lambda why: ConfigError(
            f"{self.path}: cannot read earlier results ({why})"))
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ConfigError(f"{self.path}: cannot read earlier results ({exc})") from None
        reader = csv.DictReader(io.StringIO(text))
        if reader.fieldnames is None or "run" not in reader.fieldnames:
            raise ConfigError(f"{self.path}: not a sweep's results.csv (no 'run' column)")
        for key in reader.fieldnames:
            if key not in FIRST_COLUMNS and key not in self.keys and "." in key:
                self.keys.append(key)  # a parameter an earlier sweep into this folder set
        for raw in reader:
            row = {k: _parse(v or "") for k, v in raw.items() if k is not None}
            self.rows[str(row["run"])] = row

    def __contains__(self, run: str) -> bool:
        return run in self.rows

    def add(self, row: dict[str, Any]) -> None:
        """Record one finished run and rewrite the whole file (old or new, never half)."""
        self.rows[str(row["run"])] = row
        write_atomic(self.path, self.text())

    def columns(self) -> list[str]:
        """Fixed columns, then the parameters, then every figure in the order first seen."""
        cols = [*FIRST_COLUMNS, *self.keys]
        seen = set(cols)
        for row in self.rows.values():
            for key in row:
                if key not in seen:
                    cols.append(key)
                    seen.add(key)
        return cols

    def text(self) -> str:
        """The CSV text of every row."""
        buf = io.StringIO()
        cols = self.columns()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(cols)
        for row in self.rows.values():
            writer.writerow([_cell(row.get(c)) for c in cols])
        return buf.getvalue()

    def select(self, runs: Iterable[str]) -> list[dict[str, Any]]:
        """The rows of ``runs`` that exist, in order, each with every column (None if unset)."""
        cols = self.columns()
        return [{c: self.rows[r].get(c) for c in cols} for r in runs if r in self.rows]
