"""The --out folder: refused before the run when it cannot hold one, built aside, locked."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import cogarch.compose.rundir
from cogarch.checkpoint import files
from cogarch.checkpoint.resume import resume_session
from cogarch.compose.rundir import OutputError, RunFolder, write_atomic
from cogarch.compose.session import run_session

SHORT = dict(body="kinematic", iterations=2, seed=1, progress=False,
             overrides=["run.max_cycles=15000"])
"""A run of two iterations (884 cycles)."""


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


def test_a_full_disk_at_the_end_keeps_the_last_checkpoint_to_resume(tmp_path: Path,
                                                                   monkeypatch):
    monkeypatch.setattr(cogarch.compose.rundir.os, "fdopen", lambda fd, mode: _Full(fd))
    out = tmp_path / "run"
    with pytest.raises(OutputError) as caught:
        run_session(None, out=out, **SHORT)
    partial = tmp_path / f".run.partial-{os.getpid()}"
    assert str(caught.value) == (
        f"--out {out}: cannot write curve.csv: No space left on device (the run's last "
        f"checkpoint is kept in {partial}: free some space, then continue it with "
        f"'cogarch resume {out}')"
    )
    assert _names(tmp_path) == [partial.name] and _names(partial) == ["checkpoint"]
    with pytest.raises(OutputError, match="No space left on device"):
        resume_session(out, progress=False)  # before space is freed: fails the same way
    assert _names(tmp_path) == [partial.name]  # one checkpoint kept, not a copy more
    monkeypatch.undo()  # space is free again
    summary = resume_session(out, progress=False)  # all iterations were done: only writes
    assert summary.completed and summary.iterations_done == 2
    run_session(None, out=tmp_path / "straight", **SHORT)
    assert (out / "curve.csv").read_bytes() == (tmp_path / "straight" / "curve.csv").read_bytes()
    assert _names(tmp_path) == ["run", "straight"]  # the kept folder went once resumed


def test_a_full_quota_at_a_checkpoint_keeps_the_one_before(tmp_path: Path, monkeypatch):
    sync = files._fsync_dir
    written = []

    def over_quota_at_the_second(folder: Path) -> None:
        if folder.name.startswith(".checkpoint.tmp"):
            written.append(folder)
            if len(written) == 2:
                raise OSError(errno.EDQUOT, "Disk quota exceeded")
        sync(folder)

    monkeypatch.setattr(files, "_fsync_dir", over_quota_at_the_second)
    out = tmp_path / "run"
    with pytest.raises(OutputError, match=r"Disk quota exceeded \(the run's last checkpoint is "
                       r"kept in .*: free some space, then continue it with 'cogarch resume"):
        run_session(None, out=out, checkpoint_every=200, **SHORT)
    (partial,) = tmp_path.iterdir()
    assert files.read(partial / "checkpoint").manifest["cycle"] == 200
    monkeypatch.undo()
    resume_session(out, progress=False)
    run_session(None, out=tmp_path / "straight", checkpoint_every=200, **SHORT)
    assert (out / "curve.csv").read_bytes() == (tmp_path / "straight" / "curve.csv").read_bytes()


def test_an_error_of_the_run_itself_keeps_nothing(tmp_path: Path, monkeypatch):
    def fail(*args: object) -> None:
        raise OutputError("cannot write curve.csv: the folder cannot take it")  # no errno

    monkeypatch.setattr("cogarch.compose.session.write_outputs", fail)
    with pytest.raises(OutputError, match=r"take it \(nothing written\)$"):
        run_session(None, out=tmp_path / "run", **SHORT)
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


# -- a target that is a mount point: the run is built inside it --------------------------


@pytest.fixture
def mount(tmp_path: Path, monkeypatch) -> Path:
    """A folder taken for a mount point (a fresh ext4 disk: only ``lost+found`` in it)."""
    target = tmp_path / "disk"
    (target / "lost+found").mkdir(parents=True)
    monkeypatch.setattr(cogarch.compose.rundir, "is_mount", lambda path: path == target)
    return target


def test_a_mount_point_gets_the_run_built_inside_it(mount: Path):
    with RunFolder(mount) as folder:
        assert folder.partial.parent == mount  # not beside it, on another device
        _write_run(folder, "new")
        (folder.partial / "checkpoint").mkdir()
        folder.commit()
    assert _names(mount) == ["checkpoint", "curve.csv", "lost+found", "summary.json"]
    assert _names(mount.parent) == ["disk"]


def test_overwrite_in_a_mount_point_replaces_the_old_run_whole(mount: Path):
    for name in ("curve.csv", "summary.json", "replay.html"):
        (mount / name).write_text("old")
    with pytest.raises(OutputError, match="holds a run already"):
        RunFolder(mount).__enter__()
    with RunFolder(mount, overwrite=True) as folder:
        _write_run(folder, "new")
        folder.commit()
    assert _names(mount) == ["curve.csv", "lost+found", "summary.json"]
    assert (mount / "summary.json").read_text() == "new"


def test_a_failed_move_into_a_mount_point_puts_the_old_run_back(mount: Path, monkeypatch):
    for name in ("curve.csv", "summary.json", "replay.html"):
        (mount / name).write_text("old")
    rename = os.rename

    def busy_on_the_second_file_in(src, dst) -> None:
        if Path(src).parent.name.startswith(".disk.partial-") and list(mount.glob("*.csv")):
            raise OSError(errno.EBUSY, "Device or resource busy")
        rename(src, dst)

    with RunFolder(mount, overwrite=True) as folder:
        _write_run(folder, "new")
        monkeypatch.setattr(cogarch.compose.rundir.os, "rename", busy_on_the_second_file_in)
        with pytest.raises(OutputError, match="cannot put the run in place: Device") as caught:
            folder.commit()
        monkeypatch.undo()
        assert caught.value.errno == errno.EBUSY
        assert _names(folder.partial) == ["curve.csv", "summary.json"]  # the new run, whole
    assert {n: (mount / n).read_text() for n in _names(mount) if n != "lost+found"} == {
        "curve.csv": "old", "summary.json": "old", "replay.html": "old"}


def _old_and_new(mount: Path, moved_old: list[str], moved_new: list[str]) -> Path:
    """The folders a run killed while moving its files in leaves (its PID: 999999)."""
    moving = mount / (".disk.moving-999999" if moved_new == [] else ".disk.old-999999")
    moving.mkdir()
    partial = mount / ".disk.partial-999999"
    (partial / "checkpoint").mkdir(parents=True)
    for name in ("curve.csv", "summary.json", "replay.html"):
        (moving if name in moved_old else mount).joinpath(name).write_text("old")
    for name in ("curve.csv", "summary.json"):
        (mount if name in moved_new else partial).joinpath(name).write_text("new")
    return partial


@pytest.mark.parametrize(
    ("moved_old", "moved_new"),
    [(["curve.csv"], []),  # killed while setting the old run aside
     (["curve.csv", "summary.json", "replay.html"], ["curve.csv"])],  # while moving the new in
)
def test_a_run_killed_while_moving_into_a_mount_point_gets_the_old_run_back(
    mount: Path, moved_old: list[str], moved_new: list[str]
):
    partial = _old_and_new(mount, moved_old, moved_new)
    with RunFolder(mount, overwrite=True, resuming=True) as folder:  # as cogarch resume does
        assert folder.stale() == [partial]
        assert _names(partial) == ["checkpoint", "curve.csv", "summary.json"]  # whole again
        assert {n: (mount / n).read_text() for n in _names(mount)
                if n in ("curve.csv", "summary.json", "replay.html")} == {
            "curve.csv": "old", "summary.json": "old", "replay.html": "old"}
    assert [n for n in _names(mount) if n.startswith(".disk.")] == [partial.name]


def test_a_run_killed_after_moving_into_a_mount_point_keeps_the_new_run(mount: Path):
    aside = mount / ".disk.old-999999"
    aside.mkdir()
    (aside / "summary.json").write_text("old")
    (mount / ".disk.partial-999999").mkdir()  # emptied: every new file is in
    (mount / "summary.json").write_text("new")
    with RunFolder(mount, overwrite=True):
        pass
    assert _names(mount) == ["lost+found", "summary.json"]
    assert (mount / "summary.json").read_text() == "new"


def test_a_dead_run_s_partial_folder_of_this_pid_is_not_taken_for_ours(tmp_path: Path):
    dead = tmp_path / f".run.partial-{os.getpid()}"  # as a container gives the same PID again
    (dead / "checkpoint").mkdir(parents=True)
    with pytest.raises(OutputError, match=f"left a checkpoint in {dead}0"):
        RunFolder(tmp_path / "run").__enter__()
    assert _names(tmp_path) == [f"{dead.name}0"]


# -- real mounts, in a mount namespace of their own (root only) ---------------------------


def _in_mount_namespace(script: str, tmp_path: Path) -> subprocess.CompletedProcess[str]:
    """Run ``script`` (sh) in ``unshare -m``; skip if this machine does not allow it."""
    if shutil.which("unshare") is None:
        pytest.skip("no unshare here")
    probe = tmp_path / "probe"
    probe.mkdir()
    tried = subprocess.run(["unshare", "-m", "mount", "-t", "tmpfs", "tmpfs", str(probe)],
                           capture_output=True, text=True, timeout=30)
    probe.rmdir()
    if tried.returncode != 0:
        pytest.skip(f"no mount namespace with tmpfs here ({tried.stderr.strip()})")
    env = {**os.environ, "COGARCH": str(Path(sys.executable).with_name("cogarch"))}
    return subprocess.run(["unshare", "-m", "sh", "-c", f"set -u\n{script}"], env=env,
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)


def test_a_disk_full_at_the_end_leaves_a_run_to_resume_once_space_is_free(tmp_path: Path):
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    done = _in_mount_namespace(f"""
        mount -t tmpfs -o size=1000k tmpfs {mnt}
        $COGARCH run --body kinematic --iterations 3 --quiet --checkpoint-every 100 --out {mnt}/a
        echo "run: $?"
        mount -o remount,size=50m {mnt}
        $COGARCH resume {mnt}/a --quiet > /dev/null
        echo "resume: $?"
        ls -A {mnt}
        cat {mnt}/a/curve.csv
    """, tmp_path)
    run_session(None, body="kinematic", iterations=3, progress=False, out=tmp_path / "straight")
    assert "run: 1\nresume: 0\na\n" in done.stdout, done.stdout + done.stderr
    assert done.stdout.endswith((tmp_path / "straight" / "curve.csv").read_text())
    (error,) = [line for line in done.stderr.splitlines() if line.startswith("Error:")]
    assert "No space left on device (the run's last checkpoint is kept in " in error
    assert error.endswith(f"free some space, then continue it with 'cogarch resume {mnt}/a')")


def test_a_run_into_a_mount_point_is_put_in_place(tmp_path: Path):
    """A disk of its own (tmpfs: another device) and a bind mount (the same device)."""
    mnt, source, bound = tmp_path / "mnt", tmp_path / "source", tmp_path / "bound"
    for folder in (mnt, source, bound):
        folder.mkdir()
    short = "--body kinematic --iterations 1 --quiet --checkpoint-every 100"
    done = _in_mount_namespace(f"""
        mount -t tmpfs -o size=50m tmpfs {mnt}
        $COGARCH run {short} --out {mnt} > /dev/null; echo "tmpfs: $?"
        ls -A {mnt}
        mount --bind {source} {bound}
        $COGARCH run {short} --out {bound} > /dev/null; echo "bind: $?"
        ls -A {bound}
    """, tmp_path)
    listing = "checkpoint\ncurve.csv\ncurve.png\nmap.png\npaths.png\nreplay.html\nsummary.json\n"
    assert done.stdout == f"tmpfs: 0\n{listing}bind: 0\n{listing}", done.stdout + done.stderr
