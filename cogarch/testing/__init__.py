"""Conformance checks for component authors, in the spirit of gymnasium's ``check_env``.

Each check drives a component through its protocol with seeded inputs and raises
``AssertionError`` with a message naming the component and what went wrong:
wrong types, outputs that are not finite, and runs that differ under the same seed.
Call them from a plugin's own tests::

    from cogarch.testing import check_rule
    def test_my_rule_conforms():
        check_rule(MyRule)
"""

from __future__ import annotations

from cogarch.testing.bodies import check_body
from cogarch.testing.evaluations import check_evaluation
from cogarch.testing.levels import check_level
from cogarch.testing.observers import check_observer
from cogarch.testing.rules import check_rule
from cogarch.testing.sensors import check_sensor
from cogarch.testing.worlds import check_world

__all__ = ["check_body", "check_evaluation", "check_level", "check_observer", "check_rule",
           "check_sensor", "check_world"]
