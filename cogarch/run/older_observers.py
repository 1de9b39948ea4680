"""Observers of the older form, whose callbacks take the runner: they still run, with a warning.

An observer class is of the older form when a callback it defines takes ``runner`` as its
first argument, or its ``on_phase``, ``on_iteration`` or ``on_end`` takes two arguments
(``(runner, end)``, ``(runner, record)``, ``(runner, result)``). Each class is judged once,
when a run starts; such an observer is then told through :class:`RunnerForm`, which
passes it the runner as before.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from cogarch.core.deprecation import deprecated
from cogarch.run.observers import Observer

if TYPE_CHECKING:
    from cogarch.run.observer_events import Cycle, End, Start
    from cogarch.run.runner import IterationRecord
    from cogarch.worlds.tasks import PhaseEnd

__all__ = ["CALLBACKS", "NEW_FORM", "RunnerForm", "event_observers", "takes_runner"]

CALLBACKS = ("on_start", "on_cycle", "on_phase", "on_iteration", "on_end")

NEW_FORM = ("on_start(start), on_cycle(cycle), on_phase(end), on_iteration(record), "
            "on_end(end), given the events of cogarch.run.observer_events")
"""The callbacks to write instead, as the warning names them."""


def takes_runner(cls: type) -> bool:
    """Whether observer class ``cls`` is of the older form (see the module's text)."""
    return _older(tuple(getattr(cls, name, None) for name in CALLBACKS))


@functools.cache
def _older(callbacks: tuple[Any, ...]) -> bool:
    """Whether any of the callbacks (in the order of ``CALLBACKS``; None: absent) takes the
    runner. Judged once for each set of callbacks."""
    for name, fn in zip(CALLBACKS, callbacks, strict=True):
        if fn is None or fn is getattr(Observer, name):
            continue
        try:
            given = list(inspect.signature(fn).parameters.values())
        except (TypeError, ValueError):  # a builtin: nothing to judge it by
            continue
        if inspect.isfunction(fn):  # looked up on the class: its first argument is self
            given = given[1:]
        if given and given[0].name == "runner":
            return True
        if name in ("on_phase", "on_iteration", "on_end") and not _binds(given, 1) \
                and _binds(given, 2):
            return True
    return False


def _binds(given: list[inspect.Parameter], n: int) -> bool:
    """Whether a callback taking ``given`` can be called with ``n`` positional arguments."""
    try:
        inspect.Signature(given).bind(*range(n))
    except TypeError:
        return False
    return True


def event_observers(observers: Sequence[Any], runner: Any) -> list[Any]:
    """What the runner calls for each of ``observers``: the observer, or for one of the older
    form a :class:`RunnerForm` passing it ``runner`` (with one warning for its class)."""
    out = []
    for o in observers:
        if takes_runner(type(o)):
            deprecated(f"observer {type(o).__name__}: callbacks taking the runner are the older "
                       f"form; write {NEW_FORM}")
            out.append(RunnerForm(o, runner))
        else:
            out.append(o)
    return out


class RunnerForm(Observer):
    """Tells an observer of the older form what happens as it was told before: with ``runner``
    (only the callbacks it has of its own: :class:`Observer`'s take events)."""

    def __init__(self, inner: Any, runner: Any) -> None:
        self.inner, self.runner = inner, runner
        self.own = {name for name in CALLBACKS
                    if getattr(type(inner), name, None) is not getattr(Observer, name)}

    def on_start(self, start: Start) -> None:
        if "on_start" in self.own:
            self.inner.on_start(self.runner)

    def on_cycle(self, cycle: Cycle) -> None:
        self.inner.on_cycle(self.runner)  # called only when it has one

    def on_phase(self, end: PhaseEnd) -> None:
        if "on_phase" in self.own:
            self.inner.on_phase(self.runner, end)

    def on_iteration(self, record: IterationRecord) -> None:
        if "on_iteration" in self.own:
            self.inner.on_iteration(self.runner, record)

    def on_end(self, end: End) -> None:
        if "on_end" in self.own:
            self.inner.on_end(self.runner, end.result)
