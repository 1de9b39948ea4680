"""A run's ``--out`` folder: checked before the run, built aside, renamed into place whole.

The files are written into ``.NAME.partial-PID`` beside the target and renamed to
``NAME`` only when all of them exist, so a folder holds one run's files or none.
``.NAME.lock`` (``fcntl.flock``) keeps a second live run out; a partial folder left by
a killed run is removed by the next run into the same folder, unless it holds a
checkpoint: then ``cogarch resume`` continues from it, and ``run`` refuses to start
afresh without ``--overwrite`` (docs/checkpoints.md). :func:`write_atomic` writes one
file of it whole or not at all.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from cogarch.errors import CogarchError

__all__ = ["OutputError", "RUN_FILES", "RunFolder", "holds_a_run", "write_atomic"]

RUN_FILES = (
    "curve.csv", "summary.json", "curve.png", "paths.png", "map.png", "replay.html", "checkpoint",
    "observers",
)
"""What ``cogarch run --out`` writes (``observers``: the files of observers chosen by name);
a folder with the curve or the summary holds a run."""


class OutputError(CogarchError):
    """An output folder or file cannot be made or written; the message names it."""


def holds_a_run(folder: Path) -> bool:
    """Whether ``folder`` holds a run's curve or summary."""
    return any((folder / name).exists() for name in ("curve.csv", "summary.json"))


def _fail(target: Path, exc: OSError) -> OutputError:
    where = f" ({exc.filename})" if exc.filename and Path(exc.filename) != target else ""
    return OutputError(f"--out {target}: cannot write: {exc.strerror or exc}{where}")


def _some(names: set[str] | list[str]) -> str:
    """Up to three names, sorted, and how many more."""
    shown = sorted(names)[:3]
    more = len(names) - len(shown)
    return ", ".join(shown) + (f" and {more} more" if more else "")


class RunFolder:
    """Context manager: lock ``target``, give a fresh ``partial`` folder, ``commit`` it in place.

    Leaving the block without ``commit`` (an error, a signal turned into an exception)
    removes the partial folder; the target is left as it was. With ``resuming`` the
    partial folders of killed runs are kept until :meth:`remove_stale`.
    """

    def __init__(
        self, target: str | Path, overwrite: bool = False, resuming: bool = False
    ) -> None:
        if str(target) == "":
            raise OutputError("--out: empty folder name (give a folder, e.g. --out runs/a)")
        if Path(target).is_symlink() and not Path(target).exists():
            raise OutputError(f"--out {target}: a broken symbolic link")
        self.target = Path(os.path.realpath(target))  # a link's folder is replaced, not the link
        self.overwrite = overwrite
        self.resuming = resuming
        name, parent = self.target.name, self.target.parent
        self.partial = parent / f".{name}.partial-{os.getpid()}"
        self._aside = parent / f".{name}.old-{os.getpid()}"
        self._lock_path = parent / f".{name}.lock"
        self._lock: int | None = None

    def __enter__(self) -> RunFolder:
        self._check_target()
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _fail(self.target, exc) from None
        self._acquire()
        try:
            self._put_back()
            if not self.resuming:
                self.remove_stale()
            self._check_target()  # again, under the lock
            self.partial.mkdir()
            (self.partial / ".probe").write_bytes(b"")
            (self.partial / ".probe").unlink()
        except OSError as exc:
            self._cleanup()
            raise _fail(self.target, exc) from None
        except BaseException:
            self._cleanup()
            raise
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self._cleanup()

    def commit(self) -> None:
        """Put the partial folder in place of the target (an old run is replaced whole)."""
        try:
            if self.target.exists():
                os.rename(self.target, self._aside)
                try:
                    os.rename(self.partial, self.target)
                except OSError:
                    os.rename(self._aside, self.target)
                    raise
                shutil.rmtree(self._aside, ignore_errors=True)
            else:
                os.rename(self.partial, self.target)
        except OSError as exc:
            raise OutputError(f"cannot put the run in place: {exc.strerror or exc}") from None

    def _check_target(self) -> None:
        t = self.target
        if not t.exists():
            above = next(p for p in t.parents if p.exists())
            if not above.is_dir():
                raise OutputError(f"--out {t}: {above} is a file, not a folder")
            return
        if not t.is_dir():
            raise OutputError(f"--out {t}: exists and is not a folder")
        if t == Path.cwd() or Path.cwd().is_relative_to(t):
            raise OutputError(f"--out {t}: the current folder or one above it")
        names = {p.name for p in t.iterdir()}
        if not holds_a_run(t):
            if names:
                raise OutputError(
                    f"--out {t}: not empty and holds no run ({_some(names)}): "
                    "give a new or empty folder"
                )
            return
        if not self.overwrite:
            raise OutputError(f"--out {t}: holds a run already (use --overwrite to replace it)")
        foreign = sorted(names - set(RUN_FILES))
        if foreign:
            raise OutputError(
                f"--out {t}: holds files a run does not write ({_some(foreign)}): "
                "not replacing it"
            )

    def _acquire(self) -> None:
        """Take the lock file's flock; fail at once if another live run holds it."""
        while True:
            try:
                fd = os.open(self._lock_path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise _fail(self.target, exc) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise OutputError(
                    f"--out {self.target}: another run is writing into it (lock {self._lock_path})"
                ) from None
            with contextlib.suppress(FileNotFoundError):
                if os.stat(self._lock_path).st_ino == os.fstat(fd).st_ino:
                    self._lock = fd
                    return
            os.close(fd)  # the holder removed the file as we opened it: take the new one

    def _put_back(self) -> None:
        """A run killed between its two renames left the old run aside: put it back."""
        parent, name = self.target.parent, self.target.name
        aside = [p for p in parent.glob(f".{name}.old-*") if p.name.rsplit("-", 1)[1].isdigit()]
        if aside and not self.target.exists():
            os.rename(aside[0], self.target)

    def stale(self) -> list[Path]:
        """Partial folders of killed runs into this target (under the lock, none is live)."""
        prefix = f".{self.target.name}.partial-"
        return sorted(
            p for p in self.target.parent.glob(f"{prefix}*")
            if p.name[len(prefix):].isdigit() and p != self.partial
        )

    def remove_stale(self) -> None:
        """Remove partial or set-aside folders of earlier runs (call under the lock).

        Without ``overwrite`` a partial folder holding a checkpoint is refused, not removed.
        """
        if not (self.overwrite or self.resuming):
            kept = [p for p in self.stale() if (p / "checkpoint").exists()]
            if kept:
                raise OutputError(
                    f"--out {self.target}: an interrupted run left a checkpoint in {kept[0]}: "
                    f"continue it with 'cogarch resume {self.target}', or use --overwrite to "
                    "start afresh"
                )
        name = self.target.name
        for stale in self.stale():
            shutil.rmtree(stale, ignore_errors=True)
        prefix = f".{name}.old-"
        for aside in self.target.parent.glob(f"{prefix}*"):
            if aside.name[len(prefix):].isdigit():
                shutil.rmtree(aside, ignore_errors=True)

    def _cleanup(self) -> None:
        shutil.rmtree(self.partial, ignore_errors=True)
        if self._lock is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._lock_path)
            os.close(self._lock)
            self._lock = None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write ``path`` so that it is either the old file or the complete new one, never half."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    except FileExistsError:
        raise OutputError(f"cannot write {path}: {path.parent} is not a folder") from None
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    data = text.encode("utf-8") if isinstance(text, str) else text
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # the mode an ordinary open() would give
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise OutputError(f"cannot write {path.name}: {exc.strerror or exc}") from None
        raise
