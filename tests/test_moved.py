"""Modules moved into their floor's folder still load from their old import paths."""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

import cogarch
from cogarch.core.deprecation import CogarchDeprecationWarning
from cogarch.core.moved import MOVED

PACKAGE = Path(cogarch.__file__).parent


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_path_gives_the_module_where_it_lives_now_and_names_it(old):
    new = importlib.import_module(MOVED[old])
    sys.modules.pop(old, None)
    with pytest.warns(CogarchDeprecationWarning, match=rf"{old} moved to {MOVED[old]}"):
        module = importlib.import_module(old)
    assert module is new  # one module object: its classes are the same classes
    # nothing is left at the old place to shadow the alias
    assert not (PACKAGE.parent / (old.replace(".", "/") + ".py")).exists()


def test_a_name_imported_from_an_old_path_is_the_new_one():
    sys.modules.pop("cogarch.params", None)
    with pytest.warns(CogarchDeprecationWarning):
        from cogarch.params import Params as old
    from cogarch.core.params import Params
    assert old is Params


def test_an_unknown_module_is_still_not_found():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("cogarch.no_such_module")


def test_the_motor_maps_older_name_gives_the_map_and_names_both():
    from cogarch.levels.motor import MotorMap
    from cogarch.levels.motor_maps import MotorMaps

    with pytest.warns(CogarchDeprecationWarning, match=r"MotorLevel is now MotorMap .*MotorMaps"):
        from cogarch.levels.motor import MotorLevel
    assert MotorLevel is MotorMap and MotorMaps is not MotorMap
    with pytest.warns(CogarchDeprecationWarning):
        from cogarch.levels import MotorLevel as again
    assert again is MotorMap
