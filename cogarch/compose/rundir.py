"""A run's ``--out`` folder: checked before the run, built aside, renamed into place whole.

The files are written into ``.NAME.partial-PID`` beside the target and renamed to
``NAME`` only when all of them exist, so a folder holds one run's files or none.
``.NAME.lock`` (:class:`FolderLock`) keeps a second live run out; a partial folder left by
a killed run is removed by the next run into the same folder, unless it holds a
checkpoint: then ``cogarch resume`` continues from it, and ``run`` refuses to start
afresh without ``--overwrite`` (docs/checkpoints.md). A target that is a mount point
cannot be renamed onto: then the partial folder, the lock and the old run's files wait
inside it, and the files are moved in one by one (an interrupted move is undone by the
next run). :func:`write_atomic` writes one file of it whole or not at all.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import shutil
import tempfile
from pathlib import Path
from types import TracebackType

from cogarch.core.errors import CogarchError

__all__ = [
    "FolderLock", "OutputError", "RUN_FILES", "RunFolder", "holds_a_run", "is_mount",
    "write_atomic",
]

RUN_FILES = (
    "curve.csv", "summary.json", "curve.png", "paths.png", "map.png", "replay.html", "checkpoint",
    "observers",
)
"""What ``cogarch run --out`` writes (``observers``: the files of observers chosen by name);
a folder with the curve or the summary holds a run."""


class OutputError(CogarchError):
    """An output folder or file cannot be made or written; the message names it.

    ``errno`` is the system's error (``ENOSPC``...) when the disk or the system refused,
    None when the folder itself cannot take a run."""

    def __init__(self, message: str, errno: int | None = None) -> None:
        super().__init__(message)
        self.errno = errno


def holds_a_run(folder: Path) -> bool:
    """Whether ``folder`` holds a run's curve or summary."""
    return any((folder / name).exists() for name in ("curve.csv", "summary.json"))


def _unescape(field: bytes) -> bytes:
    r"""A path of ``/proc/self/mountinfo``, where a space is ``\040`` (octal escapes)."""
    return re.sub(rb"\\([0-7]{3})", lambda m: bytes([int(m[1], 8)]), field)


def is_mount(path: Path) -> bool:
    """Whether ``path`` is a mount point, a bind mount from the same file system included
    (``os.path.ismount`` sees only a change of device)."""
    if os.path.ismount(path):
        return True
    try:
        with open("/proc/self/mountinfo", "rb") as fh:
            points = {_unescape(line.split()[4]) for line in fh}
    except (OSError, IndexError):  # not Linux: the device check is all there is
        return False
    return os.fsencode(path) in points


def _fail(target: Path, exc: OSError) -> OutputError:
    where = f" ({exc.filename})" if exc.filename and Path(exc.filename) != target else ""
    return OutputError(f"--out {target}: cannot write: {exc.strerror or exc}{where}", exc.errno)


def _some(names: set[str] | list[str]) -> str:
    """Up to three names, sorted, and how many more."""
    shown = sorted(names)[:3]
    more = len(names) - len(shown)
    return ", ".join(shown) + (f" and {more} more" if more else "")


class FolderLock:
    """Context manager: ``.NAME.lock`` beside the folder ``target``, held with ``fcntl.flock``.

    Keeps a second live writer of the same folder out (a run's ``--out``, a sweep's); the
    lock file is removed on release, and one left by a killed process is taken over.
    ``what`` names the writer in the refusal: ``another run is writing into it``.
    """

    def __init__(self, target: Path, what: str = "run", *, home: Path | None = None) -> None:
        self.target = target
        self.what = what
        self.path = (home or target.parent) / f".{target.name}.lock"
        """Beside the folder, or in ``home`` (inside a mount point, where the run is built)."""
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _fail(self.target, exc) from None
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        """Take the lock file's flock; fail at once if another live writer holds it."""
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise _fail(self.target, exc) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise OutputError(
                    f"--out {self.target}: another {self.what} is writing into it "
                    f"(lock {self.path})"
                ) from None
            with contextlib.suppress(FileNotFoundError):
                if os.stat(self.path).st_ino == os.fstat(fd).st_ino:
                    self._fd = fd
                    return
            os.close(fd)  # the holder removed the file as we opened it: take the new one

    def release(self) -> None:
        """Remove the lock file and let the flock go (nothing if not held)."""
        if self._fd is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.path)
            os.close(self._fd)
            self._fd = None


class RunFolder:
    """Context manager: lock ``target``, give a fresh ``partial`` folder, ``commit`` it in place.

    Leaving the block without ``commit`` (an error, a signal turned into an exception)
    removes the partial folder, unless :meth:`keep` kept it; the target is left as it was.
    With ``resuming`` the partial folders of killed runs are kept until the commit.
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
        self.inside = self.target.is_dir() and is_mount(self.target)
        """The target is a mount point: the run is built inside it and moved in file by file."""
        self.home = self.target if self.inside else self.target.parent
        """Where the partial folder, the lock and the old run set aside live."""
        name, pid = self.target.name, os.getpid()
        self.partial = self.home / f".{name}.partial-{pid}"
        self._aside = self.home / f".{name}.old-{pid}"
        self._moving = self.home / f".{name}.moving-{pid}"
        self._lock = FolderLock(self.target, home=self.home)
        self.replacing = False
        """Whether the target held a run when it was locked (set on entering)."""
        self._kept = False

    def __enter__(self) -> RunFolder:
        self._check_target()
        try:
            self.target.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _fail(self.target, exc) from None
        self._lock.acquire()
        try:
            self._put_back()
            self._rename_dead_namesake()
            if not self.resuming:
                self.remove_stale()
            self._check_target()  # again, under the lock
            self.replacing = holds_a_run(self.target)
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
        """Put the partial folder in place of the target (an old run is replaced whole).

        A resumed run's source, the partial folder of a killed run, is removed only now."""
        try:
            if self.inside:
                self._move_in()
            elif self.target.exists():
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
            raise OutputError(
                f"cannot put the run in place: {exc.strerror or exc}", exc.errno
            ) from None
        if self.resuming:
            self.remove_stale()

    def keep(self, names: set[str]) -> None:
        """Leave the partial folder in place on exit, with only ``names`` in it (a checkpoint
        to resume from once the disk takes the rest)."""
        for path in self.partial.iterdir():
            if path.name not in names:
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path, ignore_errors=True)
                else:
                    path.unlink(missing_ok=True)
        self._kept = True

    def _move_in(self) -> None:
        """Replace the run in a mount point file by file: the old files aside, the new ones in.

        The old files go into ``.NAME.moving-PID``, renamed ``.NAME.old-PID`` once they are
        all there; the new ones then leave the partial folder. :meth:`_put_back` undoes a
        move cut at any point (on a failure here, or by the next run after a kill).
        """
        try:
            self._moving.mkdir()
            for name in RUN_FILES:
                if os.path.lexists(self.target / name):
                    os.rename(self.target / name, self._moving / name)
            os.rename(self._moving, self._aside)
            for name in sorted(os.listdir(self.partial)):
                os.rename(self.partial / name, self.target / name)
            self.partial.rmdir()
        except OSError:
            with contextlib.suppress(OSError):
                self._put_back()
            raise
        shutil.rmtree(self._aside, ignore_errors=True)

    def _ours(self, name: str) -> bool:
        """A name inside a mount-point target that is no run's file: this module's lock,
        partial or set-aside folders, or the file system's ``lost+found``."""
        if not self.inside:
            return False
        if name in (self._lock.path.name, "lost+found"):
            return True
        stem, _, pid = name.rpartition("-")
        kinds = ("partial", "old", "moving")
        return pid.isdigit() and stem in {f".{self.target.name}.{kind}" for kind in kinds}

    def _own(self, kind: str) -> list[Path]:
        """This target's folders ``.NAME.KIND-PID`` of any run, in ``home``."""
        prefix = f".{self.target.name}.{kind}-"
        return sorted(p for p in self.home.glob(f"{prefix}*") if p.name[len(prefix):].isdigit())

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
        names = {p.name for p in t.iterdir() if not self._ours(p.name)}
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

    def _put_back(self) -> None:
        """A run killed between its renames left the old run aside: put it back.

        In a mount point: old files still moving go back; if the new run's files were not
        all moved in (its partial folder is not empty), they return to it and the old run
        comes back, else the old run is dropped.
        """
        aside = self._own("old")
        if not self.inside:
            if aside and not self.target.exists():
                os.rename(aside[0], self.target)
            return
        for moving in self._own("moving"):
            for path in moving.iterdir():
                os.rename(path, self.target / path.name)
            moving.rmdir()
        for old in aside:
            pid = old.name.rsplit("-", 1)[1]
            partial = self.home / f".{self.target.name}.partial-{pid}"
            if partial.is_dir() and any(partial.iterdir()):
                for path in self.target.iterdir():
                    if not self._ours(path.name):
                        os.rename(path, partial / path.name)
                for path in old.iterdir():
                    os.rename(path, self.target / path.name)
            shutil.rmtree(old, ignore_errors=True)

    def _rename_dead_namesake(self) -> None:
        """A partial folder of this PID is a dead run's (PIDs are reused, in a container
        often at once): give it another stale name, so that it is resumed or removed."""
        k = 0
        while os.path.lexists(self.partial):
            other = self.home / f"{self.partial.name}{k}"
            if not os.path.lexists(other):
                os.rename(self.partial, other)
            k += 1

    def stale(self) -> list[Path]:
        """Partial folders of killed runs into this target (under the lock, none is live)."""
        return [p for p in self._own("partial") if p != self.partial]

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
        for stale in self.stale():
            shutil.rmtree(stale, ignore_errors=True)
        for aside in self._own("old"):
            shutil.rmtree(aside, ignore_errors=True)

    def _cleanup(self) -> None:
        if not self._kept:
            shutil.rmtree(self.partial, ignore_errors=True)
        self._lock.release()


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
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}", exc.errno) from None
    data = text.encode("utf-8") if isinstance(text, str) else text
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # the mode an ordinary open() would give
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise OutputError(
                f"cannot write {path.name}: {exc.strerror or exc}", exc.errno
            ) from None
        raise
