"""Atomic writes of run outputs: whole files only, with the mode an ordinary open() gives."""

import os
import stat

import pytest

from cogarch.rundir import write_atomic


def test_write_atomic_replaces_whole_and_respects_umask(tmp_path):
    target = tmp_path / "out" / "curve.csv"
    old = os.umask(0o022)
    try:
        write_atomic(target, "a,b\n1,2\n")
        write_atomic(target, b"a,b\n3,4\n")
    finally:
        os.umask(old)
    assert target.read_text() == "a,b\n3,4\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o644
    assert [p.name for p in target.parent.iterdir()] == ["curve.csv"]  # no temp file left


def test_a_failed_write_leaves_the_old_file(tmp_path):
    target = tmp_path / "summary.json"
    write_atomic(target, "{}\n")
    with pytest.raises(TypeError):
        write_atomic(target, 42)  # type: ignore[arg-type]
    assert target.read_text() == "{}\n"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]
