"""A non-finite result of an evaluation component is blamed on it, by its key and kind."""

from __future__ import annotations

import importlib.metadata as metadata
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from plugin_fixtures import write_fixtures

from cogarch import plugins
from cogarch.cli import cli

RUN = ["run", "--body", "kinematic", "--iterations", "1", "--quiet",
       "--set", "run.max_cycles=300"]
LEARNED = Path(__file__).resolve().parents[1] / "examples" / "learned.toml"


@pytest.fixture(autouse=True)
def reg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> plugins.Registry:
    """The registry with the fixture plugins, the NaN evaluations among them."""
    root = write_fixtures(tmp_path)
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.delenv(plugins.PREFER_ENV, raising=False)
    registry = plugins.Registry(metadata.distributions(path=[str(root), *sys.path]))
    monkeypatch.setattr(plugins, "_REGISTRY", registry)
    return registry


@pytest.mark.parametrize(
    ("agent", "kind", "message"),
    [
        ([], "nan", "levels.context.evaluation: 'nan' returned nan for a 2-dimensional sensor "
                    "vector"),
        ([str(LEARNED)], "nan", "levels.context.evaluation: 'nan' returned nan for a "
                                "2-dimensional sensor vector"),
        ([], "nangradient", "levels.context.evaluation: 'nangradient' gave the gradient "
                            "[nan, nan] for a 2-dimensional sensor vector"),
    ],
)
def test_a_nan_from_an_evaluation_component_is_blamed_on_it(agent, kind, message):
    res = CliRunner().invoke(
        cli, [*RUN[:1], *agent, *RUN[1:], "--set", f'levels.context.evaluation={{kind="{kind}"}}']
    )
    assert res.exit_code == 1, res.output
    assert "Traceback" not in res.output
    assert res.output == f"Error: {message}\n"
