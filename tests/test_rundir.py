"""The --out folder: refused before the run when it cannot hold one, built aside, locked."""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

import cogarch.rundir
from cogarch.rundir import OutputError, RunFolder, write_atomic
from cogarch.session import run_session


def _names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def _write_run(folder: RunFolder, text: str) -> None:
    (folder.partial / "summary.json").write_text(text)
    (folder.partial / "curve.csv").write_text(text)


def test_files_appear_only_at_commit_and_nothing_else_is_left(tmp_path: Path):
    target = tmp_path / "run"
    with RunFolder(target) as folder:
        _write_run(folder, "new")
        assert not target.exists()
        assert _names(tmp_path) == [".run.lock", f".run.partial-{os.getpid()}"]
        folder.commit()
    assert _names(tmp_path) == ["run"]
    assert _names(target) == ["curve.csv", "summary.json"]


def test_an_error_inside_leaves_the_old_run_and_no_partial_folder(tmp_path: Path):
    target = tmp_path / "run"
    target.mkdir()
    (target / "summary.json").write_text("old")
    with pytest.raises(RuntimeError), RunFolder(target, overwrite=True) as folder:
        _write_run(folder, "new")
        raise RuntimeError("the run failed")
    assert _names(tmp_path) == ["run"]
    assert (target / "summary.json").read_text() == "old"


def test_a_folder_holding_a_run_is_refused_without_overwrite(tmp_path: Path):
    target = tmp_path / "run"
    target.mkdir()
    (target / "curve.csv").write_text("old")
    with pytest.raises(OutputError, match=r"holds a run already \(use --overwrite"):
        RunFolder(target).__enter__()
    assert _names(tmp_path) == ["run"]


def test_overwrite_replaces_the_old_run_as_a_whole(tmp_path: Path):
    target = tmp_path / "run"
    target.mkdir()
    for name in ("curve.csv", "summary.json", "replay.html"):
        (target / name).write_text("old")
    with RunFolder(target, overwrite=True) as folder:
        _write_run(folder, "new")
        folder.commit()
    assert _names(target) == ["curve.csv", "summary.json"]  # the old replay.html went with it
    assert (target / "summary.json").read_text() == "new"
    assert _names(tmp_path) == ["run"]


@pytest.mark.parametrize(
    ("setup", "overwrite", "message"),
    [
        (lambda t: (t.mkdir(), (t / "notes.txt").write_text("x")), False, r"holds no run \(notes"),
        (lambda t: (t.mkdir(), (t / "summary.json").write_text("x"),
                    (t / "notes.txt").write_text("x")), True, r"does not write \(notes.txt\)"),
        (lambda t: t.write_text("x"), False, "exists and is not a folder"),
        (lambda t: t.symlink_to(t.parent / "nowhere"), False, "broken symbolic link"),
    ],
)
def test_folders_that_cannot_take_a_run_are_refused(tmp_path: Path, setup, overwrite, message):
    target = tmp_path / "run"
    setup(target)
    before = _names(tmp_path)
    with pytest.raises(OutputError, match=message):
        RunFolder(target, overwrite).__enter__()
    assert _names(tmp_path) == before


def test_a_path_under_a_file_and_an_empty_name_are_refused(tmp_path: Path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match=r"file is a file, not a folder"):
        RunFolder(tmp_path / "file" / "a" / "run").__enter__()
    with pytest.raises(OutputError, match="empty folder name"):
        RunFolder("")


def test_an_unwritable_parent_fails_before_anything_runs(tmp_path: Path, monkeypatch):
    def refuse(path, *args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(path))

    monkeypatch.setattr(os, "open", refuse)
    with pytest.raises(OutputError, match=r"--out .*run: cannot write: Permission denied"):
        RunFolder(tmp_path / "run").__enter__()


def test_a_second_live_run_is_refused_by_the_lock(tmp_path: Path):
    with RunFolder(tmp_path / "run") as first:
        with pytest.raises(OutputError, match="another run is writing into it"):
            RunFolder(tmp_path / "run").__enter__()
        assert first.partial.is_dir()  # the refused one removed nothing of the live one
    assert _names(tmp_path) == []


def test_stale_partial_folders_of_killed_runs_are_removed(tmp_path: Path):
    stale = tmp_path / ".run.partial-999999"
    stale.mkdir()
    (stale / "replay.html").write_text("half")
    (tmp_path / ".run.lock").write_text("")  # a killed run leaves its lock file, unlocked
    other = tmp_path / ".other.partial-999999"
    other.mkdir()
    with RunFolder(tmp_path / "run") as folder:
        folder.commit()
    assert _names(tmp_path) == [".other.partial-999999", "run"]


def test_a_full_disk_while_writing_is_one_error_and_leaves_nothing(tmp_path: Path, monkeypatch):
    monkeypatch.setattr(cogarch.rundir.os, "fdopen", lambda fd, mode: _Full(fd))
    out = tmp_path / "run"
    with pytest.raises(OutputError) as caught:
        run_session(None, body="kinematic", iterations=1, seed=1, out=out, progress=False,
                    overrides=["run.max_cycles=15000"])
    message = str(caught.value)
    assert message.startswith(f"--out {out}: cannot write curve.csv: No space left on device")
    assert "\n" not in message
    assert _names(tmp_path) == []


class _Full:
    """A file whose writes fail as on a full disk."""

    def __init__(self, fd: int) -> None:
        self.fd = fd

    def __enter__(self) -> _Full:
        return self

    def __exit__(self, *exc: object) -> None:
        os.close(self.fd)

    def write(self, data: bytes) -> int:
        raise OSError(errno.ENOSPC, "No space left on device")


def test_write_atomic_names_the_file_it_cannot_write(tmp_path: Path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match=r"write .*/file/plot.png: .*/file is not a folder"):
        write_atomic(tmp_path / "file" / "plot.png", b"png")


def test_a_run_killed_between_its_renames_gets_the_old_run_back(tmp_path: Path):
    aside = tmp_path / ".run.old-999999"
    aside.mkdir()
    (aside / "summary.json").write_text("old")
    (tmp_path / ".run.partial-999999").mkdir()
    with pytest.raises(OutputError, match="holds a run already"):
        RunFolder(tmp_path / "run").__enter__()
    assert _names(tmp_path) == ["run"]
    assert (tmp_path / "run" / "summary.json").read_text() == "old"


def test_overwrite_through_a_link_replaces_the_linked_folder(tmp_path: Path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "summary.json").write_text("old")
    (tmp_path / "link").symlink_to(real)
    with RunFolder(tmp_path / "link", overwrite=True) as folder:
        _write_run(folder, "new")
        folder.commit()
    assert (tmp_path / "link").is_symlink() and (real / "summary.json").read_text() == "new"
    assert _names(tmp_path) == ["link", "real"]
