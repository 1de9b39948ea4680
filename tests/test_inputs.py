"""Input files: anything but a regular file, or a file beyond its kind's limit, is refused in
one line before it is read, so no input can block the CLI or be read forever."""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from cogarch.compose.config import load_config
from cogarch.core.errors import ConfigError
from cogarch.core.inputs import AGENT_FILE_LIMIT, read_input

CLI = [sys.executable, "-c", "from cogarch.cli import main; main()"]


def _cogarch(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    """The CLI in a process of at most 4 GB of address space that is killed after 60 s:
    an input read forever fails the test instead of hanging it or filling the memory."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

    return subprocess.run([*CLI, *args], cwd=cwd, capture_output=True, text=True, timeout=60,
                          preexec_fn=limit)


def _error_line(proc: subprocess.CompletedProcess[str]) -> str:
    """The one line of a refusal: exit status 1, ``Error: ...`` alone on stderr."""
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), proc.stderr
    return lines[0]


K = ["--body", "kinematic", "--iterations", "1", "--quiet", "--set", "run.max_cycles=3000"]


@pytest.mark.parametrize(
    ("args", "what"),
    [
        (["run", "in.toml", *K], "in.toml: cannot read agent file"),
        (["bench", "learning", "--body", "kinematic", "--seeds", "1", "--iterations", "1",
          "--baselines", "", "--max-cycles", "3000", "--world", "in.toml"],
         "in.toml: cannot read world file"),
        (["sweep", "in.toml", "--out", "sweep", "--workers", "1"],
         "in.toml: cannot read sweep file"),
        (["bench", "blocks", "b.png", "--report", "a=in.toml"], "cannot read in.toml"),
    ],
)
def test_a_named_pipe_as_input_is_refused_without_blocking(tmp_path: Path, args, what):
    os.mkfifo(tmp_path / "in.toml")  # no writer: open() for reading would wait for one
    line = _error_line(_cogarch(*args, cwd=tmp_path))
    assert what in line and "not a regular file: a named pipe" in line, line


def test_a_link_to_a_device_as_agent_file_is_refused_unread(tmp_path: Path):
    (tmp_path / "in.toml").symlink_to("/dev/zero")  # read_bytes() would never end
    line = _error_line(_cogarch("run", "in.toml", *K, cwd=tmp_path))
    assert "in.toml: cannot read agent file" in line, line
    assert "a character device (/dev/zero)" in line, line


def test_an_agent_file_beyond_its_limit_is_refused_from_its_size(tmp_path: Path):
    path = tmp_path / "big.toml"
    with open(path, "wb") as fh:
        fh.truncate(AGENT_FILE_LIMIT + 1)  # sparse: nothing is written, nothing need be read
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(info.value) == (
        f"{path}: cannot read agent file (larger than its limit of 4 MiB (got 4,194,305 bytes))"
    )


def test_a_file_longer_than_its_size_says_is_cut_at_the_limit():
    # /proc files are regular files of size 0 that hold text: only the read finds it too long
    status = Path("/proc/self/status")
    assert os.stat(status).st_size == 0 and len(status.read_bytes()) > 100
    with pytest.raises(ValueError, match=r"^larger than its limit of 100 bytes \(it grew while"):
        read_input(status, 100, ValueError)
    assert read_input(status, 1 << 20, ValueError).startswith(b"Name:")


def test_a_regular_file_is_read_whole_and_a_folder_is_named_as_before(tmp_path: Path):
    path = tmp_path / "a.toml"
    path.write_bytes(b"x" * 3000)
    assert read_input(path, 3000, ValueError) == b"x" * 3000
    with pytest.raises(ValueError, match=r"^Is a directory$"):
        read_input(tmp_path, 3000, ValueError)
    with pytest.raises(ValueError, match=r"^No such file or directory$"):
        read_input(tmp_path / "none", 3000, ValueError)
