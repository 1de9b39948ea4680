"""``check_observer``: an observer through real short runs, as ``cogarch run --out`` drives it.

Used through :mod:`cogarch.testing`; an observer author calls it from the plugin's tests.
"""

from __future__ import annotations

import contextlib
import inspect
import json
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cogarch.checkpoint.resume import resume_session
from cogarch.compose.session import Plan, execute, prepare_config
from cogarch.run.observers import Observer, RunSetup
from cogarch.run.older_observers import takes_runner
from cogarch.run.runner import Runner
from cogarch.testing.levels import _plain

__all__ = ["CALLBACKS", "OLDER_CALLBACKS", "check_observer"]

CALLBACKS: dict[str, tuple[str, ...]] = {
    "setup": ("run",),
    "on_start": ("start",),
    "on_cycle": ("cycle",),
    "on_phase": ("end",),
    "on_iteration": ("record",),
    "on_end": ("end",),
}
"""Each callback and the arguments the runner (``setup``: the session) passes it."""

OLDER_CALLBACKS: dict[str, tuple[str, ...]] = {
    **CALLBACKS,
    "on_start": ("runner",),
    "on_cycle": ("runner",),
    "on_phase": ("runner", "end"),
    "on_iteration": ("runner", "record"),
    "on_end": ("runner", "result"),
}
"""The same for an observer of the older form (:mod:`cogarch.run.older_observers`)."""


def check_observer(observer: Any, *, iterations: int = 3, seed: int = 0) -> None:
    """Check an observer (an instance, deep-copied for each run, or a class / factory making
    one with no arguments) through runs of the default agent on the kinematic body.

    It must have every callback, each accepting the documented arguments (an observer of
    the older form, taking the runner, is checked as such and warned of); its ``setup``
    (optional) is called with the run folder, and a context-manager observer is entered
    for each run. No callback may raise, and the observer must not change the run (the
    curve equals a run without it). Two runs with seed ``seed`` must leave the same
    ``state()`` (plain data, numbers finite) and the same files in ``observer_dir``. An
    observer with ``state()``/``restore()`` is also checkpointed after ``iterations - 1``
    iterations and resumed as a fresh copy, which must end in the straight run's state.
    """
    from cogarch.testing.common import fresh, name_of

    make = fresh(observer, tuple(CALLBACKS))
    name = name_of(observer)
    _check_signatures(make(), name)
    assert iterations >= 2, f"{name} (observer): iterations must be at least 2 (got {iterations})"
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        bare = _run(None, name, root / "bare", iterations, seed)
        first = _straight(make(), name, root / "first", iterations, seed)
        assert first[0] == bare, (
            f"{name} (observer): the run differs with the observer attached (its curve, random "
            "draws or final pose); an observer only watches (draw no random number, move "
            "nothing)"
        )
        again = _straight(make(), name, root / "again", iterations, seed)
        assert first[1:] == again[1:], (
            f"{name} (observer): two runs with seed {seed} leave different "
            f"{'states' if first[1] != again[1] else 'files in observer_dir'}"
        )
        probe = make()
        if callable(getattr(probe, "state", None)) and callable(getattr(probe, "restore", None)):
            resumed = _resumed(make, name, root / "resumed", iterations, seed)
            assert resumed == first[1], (
                f"{name} (observer): resumed from a checkpoint after {iterations - 1} "
                "iterations, it ends in another state than a straight run's; state() must "
                "hold everything the observer keeps, and restore() take it all back"
            )


def _check_signatures(observer: Any, name: str) -> None:
    """Every callback is there and takes what the runner passes it (an observer of the older
    form: each it has of its own, :class:`Observer`'s taking events)."""
    callbacks = _callbacks(observer)
    for method, args in callbacks.items():
        fn = getattr(observer, method, None)
        if fn is None and method == "setup":
            continue
        if callbacks is OLDER_CALLBACKS and getattr(type(observer), method, None) is getattr(
                Observer, method, None):
            continue
        assert callable(fn), (
            f"{name} (observer): lacks {method}({', '.join(args)}); subclass "
            "cogarch.run.observers.Observer, which has every callback"
        )
        try:
            inspect.signature(fn).bind(*args)
        except TypeError:
            raise AssertionError(
                f"{name} (observer): {method} must accept ({', '.join(args)}), as the runner "
                f"calls it (its signature is {inspect.signature(fn)})"
            ) from None


def _callbacks(observer: Any) -> dict[str, tuple[str, ...]]:
    """The callbacks of ``observer``'s form and their arguments."""
    return OLDER_CALLBACKS if takes_runner(type(observer)) else CALLBACKS


def _seen(runner: Runner) -> str:
    """What the run left at its end besides the curve: the random stream, the pose, the cycle."""
    return json.dumps(_plain({"rng": runner.rng.state(), "pose": list(runner.body.pose),
                              "cycle": runner.cycle}), sort_keys=True)


class _Watched(Observer):
    """The observer under check: each callback's exception becomes a failure naming it."""

    def __init__(self, inner: Any, name: str) -> None:
        self.inner, self.name = inner, name
        self.args = _callbacks(inner)

    def _call(self, method: str, *args: Any) -> Any:
        try:
            return getattr(self.inner, method)(*args)
        except AssertionError:
            raise
        except Exception as exc:
            raise AssertionError(
                f"{self.name} (observer): {method}({', '.join(self.args.get(method, ()))}) raised "
                f"{type(exc).__name__}: {exc}"
            ) from exc

    def __getattr__(self, attr: str) -> Any:
        """``state`` (checked plain data) and ``restore`` when the observer has them, so that
        checkpoints hold it."""
        if attr == "state" and callable(getattr(self.inner, "state", None)):
            def state() -> Any:
                data = self._call("state")
                _state_text(data, self.name)
                return data
            return state
        if attr == "restore" and callable(getattr(self.inner, "restore", None)):
            return lambda fields: self._call("restore", fields)
        raise AttributeError(attr)

    def on_start(self, start: Any) -> None:
        self._call("on_start", start)

    def on_cycle(self, cycle: Any) -> None:
        self._call("on_cycle", cycle)

    def on_phase(self, end: Any) -> None:
        self._call("on_phase", end)

    def on_iteration(self, record: Any) -> None:
        self._call("on_iteration", record)

    def on_end(self, end: Any) -> None:
        self._call("on_end", end)


class _WatchedOlder(_Watched):
    """The same for an observer of the older form: told the runner, as it expects (in the
    callbacks it has of its own; :class:`Observer`'s take events)."""

    def _told(self, method: str, *args: Any) -> None:
        if getattr(type(self.inner), method, None) is not getattr(Observer, method):
            self._call(method, *args)

    def on_start(self, runner: Any) -> None:
        self._told("on_start", runner)

    def on_cycle(self, runner: Any) -> None:
        self._told("on_cycle", runner)

    def on_phase(self, runner: Any, end: Any) -> None:  # type: ignore[override]
        self._told("on_phase", runner, end)

    def on_iteration(self, runner: Any, record: Any) -> None:  # type: ignore[override]
        self._told("on_iteration", runner, record)

    def on_end(self, runner: Any, result: Any) -> None:  # type: ignore[override]
        self._told("on_end", runner, result)


def _watched(observer: Any, name: str) -> _Watched:
    """``observer`` watched in its form; one of the older form under its own class name, so
    that the runner's warning (and its checkpointed state) names it."""
    if not takes_runner(type(observer)):
        return _Watched(observer, name)
    return type(type(observer).__name__, (_WatchedOlder,), {})(observer, name)


def _outputs(observer: Any, name: str, iterations: int, stack: contextlib.ExitStack
             ) -> Callable[[Path], list[Observer]]:
    """What the session builds into the run folder: the observer (set up and entered, when
    there is one)."""

    def outputs(folder: Path) -> list[Observer]:
        if observer is None:
            return []
        watched = _watched(observer, name)
        if callable(getattr(observer, "setup", None)):
            watched._call("setup", RunSetup(iterations, folder))
        if hasattr(observer, "__enter__") and hasattr(observer, "__exit__"):
            stack.enter_context(observer)
        return [watched]

    return outputs


def _run(observer: Any, name: str, out: Path, iterations: int, seed: int) -> str:
    """The run's curve and what it left at its end, with ``observer`` attached (None: without)."""
    config = prepare_config(None, body="kinematic", iterations=iterations, seed=seed)
    built: list[Runner] = []
    with contextlib.ExitStack() as stack:
        execute(lambda folder: Plan(config, prepare=built.append), out=out, progress=False,
                outputs=_outputs(observer, name, iterations, stack))
    return (out / "curve.csv").read_text() + _seen(built[0])


def _straight(observer: Any, name: str, out: Path, iterations: int, seed: int
              ) -> tuple[str, Any, dict[str, bytes]]:
    """The run with the observer, its final state and its files."""
    return _run(observer, name, out, iterations, seed), _state(observer, name), _files(
        out / "observers")


def _resumed(make: Callable[[], Any], name: str, out: Path, iterations: int, seed: int) -> Any:
    """The state of a fresh observer resumed from a checkpoint one iteration short."""
    _run(make(), name, out, iterations - 1, seed)
    later = make()
    with contextlib.ExitStack() as stack:
        resume_session(out, iterations=iterations, progress=False,
                       outputs=_outputs(later, name, iterations, stack))
    return _state(later, name)


def _state(observer: Any, name: str) -> str | None:
    """The observer's ``state()`` as JSON text (None without one)."""
    state = getattr(observer, "state", None)
    return _state_text(state(), name) if callable(state) else None


def _state_text(data: Any, name: str) -> str:
    """``data`` (a ``state()``) as JSON text; it must be plain data, numbers finite."""
    try:
        return json.dumps(_plain(data), allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise AssertionError(
            f"{name} (observer): state() must give JSON data, numbers finite, arrays allowed "
            f"({exc})"
        ) from None


def _files(folder: Path) -> dict[str, bytes]:
    """Every file under ``folder`` by its relative path."""
    if not folder.is_dir():
        return {}
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}
