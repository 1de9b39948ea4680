"""Things seen kept at the mean of their sightings, by hand."""

from __future__ import annotations

import pytest

from cogarch.core.errors import CheckpointError
from cogarch.levels.landmarks import MAX_LANDMARKS, Landmarks


def test_sightings_within_reach_of_a_kept_thing_are_averaged_into_it():
    marks = Landmarks(associate=3.0)
    assert marks.see("blue", 1.0, 0.0) == (1.0, 0.0)  # the first sighting: kept as seen
    assert marks.see("blue", 3.0, 0.0) == (2.0, 0.0)  # 2 from it: the mean of (1, 0), (3, 0)
    assert marks.see("blue", 2.0, 3.0) == (2.0, 1.0)  # sqrt(9) = 3, just within: mean of three
    assert marks.see("blue", 10.0, 0.0) == (10.0, 0.0)  # 8.06 from it: a second blue thing
    assert marks.see("red", 2.0, 1.0) == (2.0, 1.0)  # another look is another thing
    assert marks.state() == [["blue", 2.0, 1.0, 3], ["blue", 10.0, 0.0, 1], ["red", 2.0, 1.0, 1]]


def test_a_sighting_goes_to_the_nearest_kept_thing_of_its_look():
    marks = Landmarks(associate=5.0)
    marks.see("blue", 0.0, 0.0)
    marks.kept.append(type(marks.kept[0])("blue", 4.0, 0.0))
    assert marks.see("blue", 3.0, 0.0) == (3.5, 0.0)  # 1 from (4, 0), 3 from (0, 0)
    assert [t.sightings for t in marks.kept] == [1, 2]


def test_past_the_limit_a_sighting_is_used_as_it_is_and_kept_nowhere():
    marks = Landmarks(associate=0.5)
    for k in range(MAX_LANDMARKS):
        marks.see("blue", float(k), 0.0)
    assert marks.see("blue", -5.0, 0.0) == (-5.0, 0.0)
    assert len(marks.kept) == MAX_LANDMARKS


def test_state_round_trip_and_bad_rows_named():
    marks = Landmarks(associate=3.0)
    marks.see("blue", 1.0, 2.0)
    marks.see("blue", 2.0, 2.0)
    again = Landmarks(associate=3.0)
    again.restore(marks.state(), "agent.context.route.landmarks")
    assert again.state() == marks.state() == [["blue", 1.5, 2.0, 2]]
    for rows, fragment in [
        ("x", "expected a list"),
        ([["blue", 1.0, 2.0]], r"landmarks\[0\]: expected \[look, x, y, sightings\]"),
        ([["blue", float("nan"), 2.0, 1]], r"landmarks\[0\]"),
        ([["blue", 1.0, 2.0, 0]], r"landmarks\[0\]"),
    ]:
        with pytest.raises(CheckpointError, match=fragment):
            Landmarks(3.0).restore(rows, "agent.context.route.landmarks")
