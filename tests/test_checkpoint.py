"""Checkpoint files: every damaged or hostile one is refused in one line before a run starts,
and a checkpoint being written never replaces the previous one until it is whole."""

import hashlib
import io
import json
import os
import resource
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cogarch.checkpoint import arrays, files
from cogarch.cli import cli
from cogarch.compose.rundir import OutputError
from cogarch.compose.session import run_session
from cogarch.core.errors import CheckpointError
from cogarch.core.fields import Fields
from cogarch.core.inputs import CHECKPOINT_FILE_LIMIT
from cogarch.model.maps import PrototypeMap
from cogarch.viz.outputs import run_outputs

FILES = ("manifest.json", *files.DATA_FILES)


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A 3-iteration kinematic run with its outputs and its end-of-run checkpoint."""
    out = tmp_path_factory.mktemp("ckpt") / "run"
    run_session(None, body="kinematic", iterations=3, seed=0, out=out, progress=False,
                outputs=run_outputs)
    return out


@pytest.fixture
def run(finished: Path, tmp_path: Path) -> Path:
    """A copy of the finished run, free to damage."""
    import shutil

    target = tmp_path / "run"
    shutil.copytree(finished, target)
    return target


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _assert_refused(run: Path, *words: str) -> str:
    """Resume ``run``: exit 1, one line naming the fault, nothing changed, nothing left over."""
    before = _snapshot(run)
    result = CliRunner().invoke(cli, ["resume", str(run), "--iterations", "6", "--quiet"])
    assert result.exit_code == 1, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: checkpoint"), result.output
    assert lines[0].count("checkpoint ") == 1, lines[0]  # one fault, said once
    for word in words:
        assert word in lines[0], lines[0]
    assert _snapshot(run) == before
    assert sorted(p.name for p in run.parent.iterdir()) == ["run"]  # no partial folder, no lock
    return lines[0]


def _rehash(run: Path) -> None:
    """Make the manifest's hashes fit the files again (a hostile, consistent checkpoint)."""
    manifest_path = run / "checkpoint" / "manifest.json"
    manifest = json.loads(manifest_path.read_text())
    for name in files.DATA_FILES:
        data = (run / "checkpoint" / name).read_bytes()
        manifest["files"][name] = hashlib.sha256(data).hexdigest()
    manifest_path.write_text(json.dumps(manifest))


def _npz(path: Path, **arrays: np.ndarray) -> None:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())


def _change_array(run: Path, pick, change) -> str:
    """Replace the first array of arrays.npz whose key ``pick`` accepts by ``change(array)``,
    rehash, and return the key."""
    path = run / "checkpoint" / "arrays.npz"
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    key = next(k for k in arrays if pick(k))
    arrays[key] = change(arrays[key])
    _npz(path, **arrays)
    _rehash(run)
    return key


@pytest.mark.parametrize("damage", ["empty", "truncated", "random"])
@pytest.mark.parametrize("name", FILES)
def test_each_damaged_file_is_refused(run: Path, name: str, damage: str):
    path = run / "checkpoint" / name
    data = path.read_bytes()
    path.write_bytes(
        {"empty": b"", "truncated": data[: len(data) // 2],
         "random": np.random.default_rng(1).bytes(300)}[damage]
    )
    if name != "manifest.json":
        _assert_refused(run, name, "sha256 does not match")
    else:
        _assert_refused(run, name, {"empty": "empty file", "truncated": "not valid JSON",
                             "random": "not UTF-8"}[damage])


@pytest.mark.parametrize("name", files.DATA_FILES)
def test_random_bytes_with_a_matching_hash_are_refused_by_their_format(run: Path, name: str):
    (run / "checkpoint" / name).write_bytes(np.random.default_rng(2).bytes(300))
    _rehash(run)
    _assert_refused(run, name, "not an .npz" if name.endswith(".npz") else "not UTF-8")


def test_a_newer_format_version_is_refused(run: Path):
    path = run / "checkpoint" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["format"] = files.FORMAT_VERSION + 1
    path.write_text(json.dumps(manifest))
    _assert_refused(run, f"format version {files.FORMAT_VERSION + 1} is newer")


def test_a_changed_byte_is_a_hash_mismatch(run: Path):
    path = run / "checkpoint" / "maps.json"
    text = path.read_text()
    path.write_text(text.replace('"dim": 2', '"dim": 3', 1))
    assert path.read_text() != text
    _assert_refused(run, "maps.json", "sha256 does not match")


def test_a_map_array_of_the_wrong_shape_is_refused(run: Path):
    key = _change_array(run, lambda k: k.endswith("/vectors"),
                        lambda a: np.zeros((a.shape[0] + 1, a.shape[1])))
    _assert_refused(run, "shape", key.split("/")[1])


def test_a_body_array_of_the_wrong_shape_is_refused(run: Path):
    path = run / "checkpoint" / "body.npz"
    _npz(path, pose=np.zeros(3), actuated=np.zeros(2))
    _rehash(run)
    _assert_refused(run, "body.pose", "shape (4,)")


def test_nan_in_json_is_refused(run: Path):
    path = run / "checkpoint" / "agent.json"
    agent = json.loads(path.read_text())
    agent["prev_eval"] = float("nan")
    path.write_text(json.dumps(agent))  # json writes NaN unless told not to
    _rehash(run)
    _assert_refused(run, "agent.json", "NaN")


def test_nan_in_an_array_is_refused(run: Path):
    path = run / "checkpoint" / "body.npz"
    _npz(path, pose=np.array([0.0, np.nan, 0.0, 0.0]), actuated=np.zeros(2))
    _rehash(run)
    _assert_refused(run, "body.npz", "NaN")


class _Trap:
    """Unpickling this would create the file ``marker``."""

    marker = ""

    def __reduce__(self):
        return (open, (self.marker, "w"))


def test_a_pickled_object_in_an_npz_is_refused_and_never_run(run: Path, tmp_path: Path):
    marker = tmp_path / "code-ran"
    _Trap.marker = str(marker)
    path = run / "checkpoint" / "body.npz"
    np.savez(path, pose=np.array([_Trap()], dtype=object), actuated=np.zeros(2))
    _rehash(run)
    _assert_refused(run, "body.npz", "pickled")
    assert not marker.exists()


def test_a_value_of_the_wrong_type_is_refused_by_name(run: Path):
    path = run / "checkpoint" / "agent.json"
    agent = json.loads(path.read_text())
    agent["levels"]["sensor"]["cells"]["explore"]["firing"] = "north"
    path.write_text(json.dumps(agent))
    _rehash(run)
    _assert_refused(run, "agent.levels.sensor.cells.explore.firing", "expected an integer")


def _replay_state(run: Path) -> tuple[Path, dict]:
    path = run / "checkpoint" / "observers.json"
    return path, json.loads(path.read_text())


def test_a_replay_sample_of_the_wrong_shape_is_refused_by_name(run: Path):
    path, observers = _replay_state(run)
    observers["ReplayRecorder"]["samples"][3]["pose"] = [0.0, 1.0]
    path.write_text(json.dumps(observers))
    _rehash(run)
    _assert_refused(run, "observers.ReplayRecorder.samples[3].pose", "list of 3 finite numbers")


def test_replay_samples_out_of_cycle_order_are_refused(run: Path):
    path, observers = _replay_state(run)
    samples = observers["ReplayRecorder"]["samples"]
    samples[1], samples[2] = samples[2], samples[1]
    path.write_text(json.dumps(observers))
    _rehash(run)
    _assert_refused(run, "observers.ReplayRecorder.samples", "not in cycle order")


def test_a_replay_field_of_the_wrong_shape_is_refused(run: Path):
    _change_array(run, lambda k: k.startswith("observers/") and k.endswith("/values"),
                  lambda a: np.zeros((3, 3)))
    _assert_refused(run, "observers.ReplayRecorder.fields[0].values", "shape (41, 41)")


def test_a_replay_map_copy_with_fractional_node_ids_is_refused(run: Path):
    _change_array(run, lambda k: k.startswith("observers/") and k.endswith("/nodes"),
                  lambda a: a + np.array([0.5, 0.0, 0.0]))
    _assert_refused(run, "nodes: node ids are not integers")


def test_a_replay_map_copy_in_an_unknown_space_is_refused_by_name(run: Path):
    path, observers = _replay_state(run)
    name, kept = next(iter(observers["ReplayRecorder"]["maps"].items()))
    kept[0]["space"] = "nowhere"
    path.write_text(json.dumps(observers))
    _rehash(run)
    _assert_refused(run, f"observers.ReplayRecorder.maps.{name}[0].space", "'nowhere' is none of")


def test_a_replay_sample_with_a_fractional_firing_node_is_refused_by_name(run: Path):
    path, observers = _replay_state(run)
    sample = next(s for s in observers["ReplayRecorder"]["samples"] if s["firing"])
    sample["firing"][next(iter(sample["firing"]))] = 2.5
    path.write_text(json.dumps(observers))
    _rehash(run)
    _assert_refused(run, "observers.ReplayRecorder.samples[", "firing.", "expected an integer")


def test_a_missing_checkpoint_is_refused(tmp_path: Path):
    result = CliRunner().invoke(cli, ["resume", str(tmp_path / "none")])
    assert result.exit_code == 1
    assert "no checkpoint there" in result.output


def _state(cycle: int) -> tuple[dict, dict, dict, dict]:
    manifest = {"format": files.FORMAT_VERSION, "cycle": cycle, "random": {}, "runner": {},
                "task": {}}
    return manifest, {"x": cycle}, {"pose": np.zeros(4)}, {}


def test_a_failed_write_keeps_the_previous_checkpoint(tmp_path: Path, monkeypatch):
    target = tmp_path / "checkpoint"
    files.write(target, *_state(1))
    calls = {"n": 0}
    real = os.fsync

    def failing(fd: int) -> None:
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(28, "No space left on device")
        real(fd)

    monkeypatch.setattr(os, "fsync", failing)
    with pytest.raises(OutputError, match="No space left on device"):
        files.write(target, *_state(2))
    monkeypatch.setattr(os, "fsync", real)
    assert files.read(target).manifest["cycle"] == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint"]


def test_a_write_cut_between_its_renames_leaves_the_previous_checkpoint_found(tmp_path: Path):
    files.write(tmp_path / "checkpoint", *_state(1))
    os.rename(tmp_path / "checkpoint", tmp_path / files.OLD)  # killed right after this rename
    found = files.find(tmp_path)
    assert found == tmp_path / files.OLD
    assert files.read(found).manifest["cycle"] == 1


def test_a_map_comes_back_whole_with_tuples_for_its_rules():
    m = PrototypeMap(2, name="m")
    a, b, c = m.add_node([0.1, 0.2]), m.add_node([0.3, 0.4]), m.add_node([0.5, 0.6])
    m.transition(a, b)
    m.transition(b, c)
    m.remove_node(a)  # rows move: the row order must come back as it was
    m.graph.graph["pruned_at"] = (1, 3, 2)
    state = json.loads(json.dumps({k: v for k, v in m.snapshot().items()
                                   if k not in ("vectors", "origins")}))
    state["vectors"], state["origins"] = m.vectors()[1], m.origins()[1]
    back = PrototypeMap(2, name="m")
    back.restore(Fields(state, "m"))
    assert list(back) == list(m) == [c, b]
    assert back.graph.graph["pruned_at"] == (1, 3, 2)
    assert back.state(b, c) == m.state(b, c) == 10.0
    assert back.add_node([0.0, 0.0]) == m.add_node([0.0, 0.0]) == 3


def test_restoring_a_map_of_another_dimension_is_refused():
    m = PrototypeMap(3, name="m")
    with pytest.raises(CheckpointError, match="dim: 2 is not this map's dimension 3"):
        m.restore(Fields(PrototypeMap(2, name="m").snapshot(), "m"))


def test_a_runner_state_that_does_not_add_up_is_refused(run: Path):
    path = run / "checkpoint" / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest["runner"]["iteration_start"] += 1
    path.write_text(json.dumps(manifest))
    _assert_refused(run, "runner.iteration_start", "is not the cycles of its iterations")


def test_a_huge_integer_is_refused_without_a_traceback(run: Path):
    path = run / "checkpoint" / "manifest.json"
    path.write_text(path.read_text().replace('"cycle": ', '"cycle": ' + "9" * 5000, 1))
    _assert_refused(run, "manifest.json", "not valid JSON")


CLI = [sys.executable, "-c", "from cogarch.cli import main; main()"]


def _refused_apart(run: Path, *words: str) -> str:
    """As :func:`_assert_refused`, with the resume in a process of at most 4 GB of address
    space killed after 60 s: a file that blocks or never ends fails instead of hanging."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))

    before = _snapshot(run)
    proc = subprocess.run([*CLI, "resume", str(run), "--iterations", "6", "--quiet"],
                          capture_output=True, text=True, timeout=60, preexec_fn=limit)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: checkpoint"), proc.stderr
    for word in words:
        assert word in lines[0], lines[0]
    assert _snapshot(run) == before
    assert sorted(p.name for p in run.parent.iterdir()) == ["run"]
    return lines[0]


@pytest.mark.parametrize("name", ["manifest.json", "agent.json", "arrays.npz"])
def test_a_checkpoint_file_that_is_a_named_pipe_is_refused_without_blocking(run: Path, name):
    path = run / "checkpoint" / name
    path.unlink()
    os.mkfifo(path)  # no writer: open() for reading would wait for one
    line = _refused_apart(run)
    assert f"{path}: cannot read: not a regular file: a named pipe" in line, line


def test_a_checkpoint_file_linked_to_a_device_is_refused_unread(run: Path):
    path = run / "checkpoint" / "maps.json"
    path.unlink()
    path.symlink_to("/dev/zero")  # read_bytes() would never end
    line = _refused_apart(run)
    assert f"{path}: cannot read: not a regular file: a character device (/dev/zero)" in line, line


def test_a_checkpoint_file_beyond_its_limit_is_refused_from_its_size(run: Path):
    path = run / "checkpoint" / "observers.json"
    with open(path, "wb") as fh:
        fh.truncate(CHECKPOINT_FILE_LIMIT + 1)  # sparse: nothing need be read to refuse it
    _assert_refused(run, f"{path}: cannot read: larger than its limit of 256 MiB "
                         "(got 268,435,457 bytes)")


def _npy(header: dict, payload: bytes) -> bytes:
    """An npy member with the given header dict and data bytes (which need not fit it)."""
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, header)
    return buf.getvalue() + payload


def _replace_member(run: Path, name: str, key: str, data: bytes) -> None:
    """Put ``key.npy`` = ``data`` into the checkpoint's ``name`` (in place of one so named)."""
    path = run / "checkpoint" / name
    with zipfile.ZipFile(path) as old:
        members = {i.filename: old.read(i) for i in old.infolist()}
    members[f"{key}.npy"] = data
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as new:
        for member, content in members.items():
            new.writestr(member, content)
    _rehash(run)


def test_an_array_whose_header_claims_a_huge_shape_is_refused_before_allocating(run: Path):
    huge = _npy({"descr": "<f8", "fortran_order": False, "shape": (10**12,)}, b"\0" * 64)
    _replace_member(run, "body.npz", "pose", huge)  # np.load would allocate 7.3 TiB
    _assert_refused(run, "body.npz", "array 'pose' declares shape (1000000000000,) of float64 "
                    "(8,000,000,000,000 bytes), beyond the limit of 256 MiB")


def test_referred_arrays_declaring_more_than_the_limit_in_all_are_refused(run: Path,
                                                                         monkeypatch):
    monkeypatch.setattr(arrays, "ARRAYS_LIMIT", 2**20)  # 1 MiB, so the zeros stay small
    zeros = _npy({"descr": "<f8", "fortran_order": False, "shape": (2**17 + 1,)},
                 bytes(2**20 + 8))
    _replace_member(run, "arrays.npz", "random/normal", zeros)  # the first; deflated to 1 KB
    assert (run / "checkpoint" / "arrays.npz").stat().st_size < 2**18
    _assert_refused(run, "arrays.npz", "array 'random/normal' declares shape (131073,) of "
                    "float64 (1,048,584 bytes), beyond the limit of 1 MiB of arrays in one archive")
    _replace_member(run, "arrays.npz", "random/normal", _npy(
        {"descr": "<f8", "fortran_order": False, "shape": (2**17 - 1,)}, bytes(2**20 - 8)))
    _assert_refused(run, "arrays.npz", "array 'random/uniform' declares shape (4096,) of "
                    "float64 (32,768 bytes, 1,081,336 with the arrays before it), beyond the "
                    "limit of 1 MiB")


def test_an_array_whose_header_claims_more_than_it_holds_is_refused(run: Path):
    short = _npy({"descr": "<f8", "fortran_order": False, "shape": (1000,)}, b"\0" * 64)
    _replace_member(run, "body.npz", "pose", short)
    _assert_refused(run, "body.npz", "array 'pose' declares shape (1000,) of float64 "
                    "(8,000 bytes) but holds 64 bytes (damaged)")


def test_an_array_nothing_refers_to_is_refused_unread(run: Path):
    buf = io.BytesIO()
    np.save(buf, np.zeros(10**6))
    _replace_member(run, "arrays.npz", "junk", buf.getvalue())
    _assert_refused(run, "arrays.npz", "array 'junk' is referred to by nothing (refused unread)")
