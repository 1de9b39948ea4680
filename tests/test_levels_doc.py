"""docs/levels.md: its example level works as written, and the conformance kit catches faults."""

from __future__ import annotations

import importlib.metadata as metadata
import re
import sys
from pathlib import Path

import pytest

from cogarch import plugins
from cogarch.compose.build import build_runner
from cogarch.compose.config import load_config
from cogarch.levels.hand_made_sensor import HandMadeSensor
from cogarch.plugins import Registry
from cogarch.testing import check_level

DOC = Path(__file__).parents[1] / "docs" / "levels.md"


def _block(after: str, lang: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index(after)
    return re.search(rf"```{lang}\n(.*?)```", text[start:], re.S).group(1)


@pytest.fixture
def quadrants(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    (tmp_path / "cogarch_quadrants.py").write_text(_block("`cogarch_quadrants.py`:", "python"))
    info = tmp_path / "cogarch_quadrants-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: cogarch-quadrants\nVersion: 0.1\n")
    toml = _block("Register it in the plugin's", "toml")
    group, entry = re.search(r'\[project\.entry-points\."(.*?)"\]\n(.*)', toml).groups()
    (info / "entry_points.txt").write_text(f"[{group}]\n{entry.replace(chr(34), '')}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(plugins, "_REGISTRY",
                        Registry(metadata.distributions(path=[str(tmp_path), *sys.path])))
    import cogarch_quadrants

    yield cogarch_quadrants
    sys.modules.pop("cogarch_quadrants", None)


def test_the_example_level_conforms(quadrants, monkeypatch):
    import cogarch.testing

    checked: list = []

    def recording(level, params=None, **kw):
        check_level(level, params, **kw)  # raises AssertionError on any fault
        checked.append((level, params))

    monkeypatch.setattr(cogarch.testing, "check_level", recording)
    namespace: dict = {}
    exec(_block("Check it with the conformance kit", "python"), namespace)  # the doc's own test
    namespace["test_conforms"]()
    # the doc's test checked the example level twice, the second time with spacing 2.0
    assert [(lv, p) for lv, p in checked] == [
        (quadrants.Quadrants, None), (quadrants.Quadrants, quadrants.QuadrantParams(spacing=2.0))
    ]

    class Forgetful(quadrants.Quadrants):
        def restore(self, f):
            return None

    with pytest.raises(AssertionError, match="does not give back the same state"):
        check_level(Forgetful)  # and the kit would have caught a level that forgets its state


def test_the_example_level_runs_in_place_of_the_sensor_level(quadrants):
    command = _block("Run an agent with it in place", "")
    override = re.search(r"--set '(.*?)'", command).group(1)
    config = load_config(None, ['body.kind="kinematic"', "run.max_cycles=2000", override])
    runner = build_runner(config, seed=0)
    runner.run(5)
    agent = runner.controller
    assert type(agent.level("sensor")).__name__ == "Quadrants"
    assert agent.level("sensor").params.spacing == 4.0
    assert sorted(agent.level("motor").maps) == sorted(
        f"{c}.q{n}" for c in ("explore", "retreat") for n in range(4)
    )
    view = agent.snapshot("active").level("sensor")
    assert view.maps[0].space == "world" and len(view.maps[0].nodes) == 4


class _Forgetful(HandMadeSensor):
    """Says it gives a field it never sets."""

    gives = ("owner", "context_switch")


class _Noisy(HandMadeSensor):
    """Draws from a generator of its own, so two runs under one seed differ."""

    import random as _random

    _draws = _random.Random()

    def step(self, signal, rng):
        signal = super().step(signal, rng)
        if self._draws.random() < 0.5:
            signal.owner = next(iter(self.owners()))
        return signal


class _Amnesic(HandMadeSensor):
    """Restores nothing."""

    def restore(self, f):
        return None


@pytest.mark.parametrize(
    ("level", "message"),
    [
        (_Forgetful, "gives 'context_switch' but left it unset"),
        (_Noisy, "two runs with seed 0 differ"),
        (_Amnesic, r"restore\(state\(\)\) does not give back the same state"),
    ],
)
def test_the_conformance_kit_names_what_is_wrong(level, message):
    with pytest.raises(AssertionError, match=message):
        check_level(level, cycles=400)
