"""The thesis's mechanisms by hand: evaluation (IX-XI), gradient (XII, XIII) in both readings,
exploration noise (IV-VIII) in both readings, and bidirectional optimisation (3.4.4)."""

from __future__ import annotations

import math
import statistics

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cogarch.core.rng import RandomStream
from cogarch.levels.motor import MotorMap, MotorSettings
from cogarch.model.evaluation import GradientParams, GradientSmoother, extrapolated_evaluation
from cogarch.model.exploration import ExplorationParams, noise_radius, randomise
from cogarch.model.optimise import optimise


class ScriptedRandom:
    """A stand-in for RandomStream that serves given draws in order."""

    def __init__(self, uniform=(), normal=()):
        self._u = list(uniform)
        self._n = list(normal)

    def uniform(self) -> float:
        return self._u.pop(0)

    def normal(self) -> float:
        return self._n.pop(0)

    def exhausted(self) -> bool:
        return not self._u and not self._n


# -- evaluation (IX-XI) --------------------------------------------------------------


def test_extrapolated_evaluation_by_hand():
    pts, vals = [(3.0, 4.0), (0.0, 1.0)], [1.0, -1.0]
    # at (0, 0): distances 5 and 1; 1/(1+5) * 1 + 1/(1+1) * -1 = 0.166667 - 0.5 = -0.333333
    assert extrapolated_evaluation((0.0, 0.0), pts, vals) == pytest.approx(-1 / 3, abs=1e-12)
    # at (3, 4): distances 0 and sqrt(18) = 4.242641; 1 - 1/5.242641 = 1 - 0.190744 = 0.809256
    assert extrapolated_evaluation((3.0, 4.0), pts, vals) == pytest.approx(0.809256, abs=1e-6)


def test_extrapolated_evaluation_in_three_dimensions_and_empty():
    # distance from (1, 2, 2) to the origin is 3; 2 / (1 + 3) = 0.5
    assert extrapolated_evaluation((1.0, 2.0, 2.0), [(0.0, 0.0, 0.0)], [2.0]) == 0.5
    assert extrapolated_evaluation((1.0, 2.0), [], []) == 0.0


def test_thesis_arena_evaluation_at_home():
    # (+-6, +-6) at 8.485281 (values -1, +1, +1, -1 cancel) and (0, 8) at 8: 1 / 9 = 0.111111
    pts = [(6, 6), (-6, 6), (-6, -6), (6, -6), (0, 8)]
    vals = [-1, 1, 1, -1, 1]
    assert extrapolated_evaluation((0.0, 0.0), pts, vals) == pytest.approx(1 / 9, abs=1e-12)


def test_extrapolated_evaluation_rejects_mismatched_lengths():
    with pytest.raises(ValueError):
        extrapolated_evaluation((0.0, 0.0), [(1.0, 1.0)], [1.0, 2.0])
    with pytest.raises(ValueError):
        extrapolated_evaluation((0.0, 0.0), [(1.0, 1.0, 1.0)], [1.0])


# -- gradient and smoothing (XII, XIII) ----------------------------------------------


def test_gradient_average_reading_by_hand():
    s = GradientSmoother(GradientParams(need=0.1, ssc=20.0, smoothing="average"))
    assert s.value == 1.0  # starts at the reset value
    # delta 0.2: g = 0.2/2 - 0.1 = 0.0;  smooth = (0.0 + 1 * 19) / 20 = 0.95
    assert s.update(0.2) == pytest.approx(0.0, abs=1e-15)
    assert s.value == pytest.approx(0.95, abs=1e-12)
    # delta -0.2: g = -0.1 - 0.1 = -0.2;  smooth = (-0.2 + 0.95 * 19) / 20 = 17.85 / 20 = 0.8925
    assert s.update(-0.2) == pytest.approx(-0.2)
    assert s.value == pytest.approx(0.8925, abs=1e-12)
    # delta 0.6: g = 0.3 - 0.1 = 0.2;  smooth = (0.2 + 0.8925 * 19) / 20 = 17.1575 / 20 = 0.857875
    assert s.update(0.6) == pytest.approx(0.2)
    assert s.value == pytest.approx(0.857875, abs=1e-12)


def test_gradient_leaky_reading_by_hand():
    s = GradientSmoother(GradientParams(need=0.1, ssc=20.0, smoothing="leaky"))
    # delta 0.2: g = 0.0;  smooth = 0.0 + 1 * 19/20 = 0.95
    s.update(0.2)
    assert s.value == pytest.approx(0.95, abs=1e-12)
    # delta -0.2: g = -0.2;  smooth = -0.2 + 0.95 * 0.95 = -0.2 + 0.9025 = 0.7025
    s.update(-0.2)
    assert s.value == pytest.approx(0.7025, abs=1e-12)
    # delta 0.6: g = 0.2;  smooth = 0.2 + 0.7025 * 0.95 = 0.2 + 0.667375 = 0.867375
    s.update(0.6)
    assert s.value == pytest.approx(0.867375, abs=1e-12)


def test_steady_states_of_the_two_readings_differ_by_ssc():
    # constant g = 0.02/2 - 0 = 0.01: the average settles at g, the leaky sum at g * ssc = 0.2
    avg = GradientSmoother(GradientParams(need=0.0, ssc=20.0, smoothing="average"))
    leaky = GradientSmoother(GradientParams(need=0.0, ssc=20.0, smoothing="leaky"))
    for _ in range(2000):
        avg.update(0.02)
        leaky.update(0.02)
    assert avg.value == pytest.approx(0.01, rel=1e-9)
    assert leaky.value == pytest.approx(0.2, rel=1e-9)


def test_ssc_one_means_no_smoothing_and_reset_restores_the_reset_value():
    s = GradientSmoother(GradientParams(need=0.0, ssc=1.0, reset=0.01))
    assert s.value == 0.01
    s.update(-0.5)  # g = -0.25; smooth = (-0.25 + 0.01 * 0) / 1
    assert s.value == -0.25
    s.reset()
    assert s.value == 0.01


# -- exploration noise (IV-VIII) -----------------------------------------------------


def test_noise_radius_by_hand():
    p = ExplorationParams(radius_max=0.6)
    assert noise_radius(0.0, p) == pytest.approx(0.3, abs=1e-15)  # -(0.3) tanh(0) + 0.3
    # eval 0.5: tanh(1) = 0.761594; -0.3 * 0.761594 + 0.3 = 0.071522
    assert noise_radius(0.5, p) == pytest.approx(0.071522, abs=1e-6)
    # eval -0.5: 0.3 * 0.761594 + 0.3 = 0.528478
    assert noise_radius(-0.5, p) == pytest.approx(0.528478, abs=1e-6)
    assert noise_radius(-20.0, p) == pytest.approx(0.6, abs=1e-12)
    assert noise_radius(20.0, p) == pytest.approx(0.0, abs=1e-12)


def test_squared_reading_by_hand():
    p = ExplorationParams(radius_max=0.6, noise="squared")
    # radius 0.3 at eval 0. Dimension 1, v = 0.9:
    #   rPos = 0.3 (0.8^2 + 0.6^2) / 2 = 0.15; 0.9 + 0.15 >= 1, so rPos *= (1 - 0.9): 0.015   (V)
    #   rNeg = 0.3 (0.5^2 + 0.5^2) / 2 = 0.075; 0.9 - 0.075 >= -1: unchanged
    #   v' = 0.9 + 0.015 - 0.075 = 0.84                                                     (VII)
    # Dimension 2, v = -0.95:
    #   rPos = 0.3 (0.2^2 + 0.4^2) / 2 = 0.03; -0.92 < 1: unchanged
    #   rNeg = 0.3 (0.9^2 + 0.7^2) / 2 = 0.195; -0.95 - 0.195 < -1, so rNeg *= 0.05: 0.00975  (VI)
    #   v' = -0.95 + 0.03 - 0.00975 = -0.92975
    rng = ScriptedRandom(uniform=[0.8, 0.6, 0.5, 0.5, 0.2, 0.4, 0.9, 0.7])
    out = randomise([0.9, -0.95], 0.0, p, rng)
    assert out == pytest.approx([0.84, -0.92975], abs=1e-12)
    assert rng.exhausted()  # four uniform draws per dimension


def test_gaussian_reading_by_hand():
    p = ExplorationParams(radius_max=0.6, noise="gaussian")
    # radius 0.3: 0.2 + 0.3 * 0.5 = 0.35; -0.1 + 0.3 * -1 = -0.4; 0.5 + 0.3 * 10 = 3.5 -> 1
    out = randomise([0.2, -0.1, 0.5], 0.0, p, ScriptedRandom(normal=[0.5, -1.0, 10.0]))
    assert out == pytest.approx([0.35, -0.4, 1.0], abs=1e-12)


def test_gaussian_noise_has_standard_deviation_radius():
    p = ExplorationParams(radius_max=0.6, noise="gaussian")
    rng = RandomStream(7)
    xs = [randomise([0.0], 0.0, p, rng)[0] for _ in range(20_000)]
    assert statistics.fmean(xs) == pytest.approx(0.0, abs=0.01)
    assert statistics.pstdev(xs) == pytest.approx(0.3, rel=0.03)  # clamping at 3.3 sd is negligible


def test_squared_noise_is_bounded_by_the_radius_and_centred():
    p = ExplorationParams(radius_max=0.6, noise="squared")
    rng = RandomStream(3)
    xs = [randomise([0.0], 0.0, p, rng)[0] for _ in range(20_000)]
    assert max(abs(x) for x in xs) < 0.3  # rPos, rNeg in [0, radius): |rPos - rNeg| < radius
    assert statistics.fmean(xs) == pytest.approx(0.0, abs=0.005)  # symmetric
    # each of rPos, rNeg has mean radius * (1/3 + 1/3) / 2 = 0.1; variance of rnd^2 is 4/45, so
    # var(rPos) = 0.09 * 2 * (4/45) / 4 = 0.004; var(x) = 0.008; sd = 0.089443
    assert statistics.pstdev(xs) == pytest.approx(0.089443, rel=0.03)


@settings(max_examples=300, deadline=None)
@given(
    v=st.lists(st.floats(-1.0, 1.0), min_size=1, max_size=4),
    evaluation=st.floats(-50.0, 50.0),
    radius_max=st.floats(0.0, 5.0),
    noise=st.sampled_from(["squared", "gaussian"]),
    seed=st.integers(0, 2**32),
)
def test_randomised_activation_stays_in_bounds(v, evaluation, radius_max, noise, seed):
    p = ExplorationParams(noise=noise, radius_max=radius_max)
    out = randomise(v, evaluation, p, RandomStream(seed))
    assert len(out) == len(v)
    assert all(math.isfinite(x) and -1.0 <= x <= 1.0 for x in out)


@pytest.mark.parametrize(
    ("v", "draws", "expected"),
    [
        # radius 0.3 (eval 0, radius_max 0.6). rPos = 0.3 (0.9^2 + 0.9^2) / 2 = 0.243:
        # 0.95 + 0.243 >= 1, so V scales it by 1 - 0.95: 0.01215. rNeg = 0.3 (0.01 + 0.09) / 2
        # = 0.015: 0.95 - 0.015 = 0.935 >= -1, kept. v' = 0.95 + 0.01215 - 0.015 = 0.94715
        (0.95, [0.9, 0.9, 0.1, 0.3], 0.94715),
        # rPos = 0.3 (0.04 + 0.16) / 2 = 0.03, kept; rNeg = 0.3 (1 + 0.81) / 2 = 0.2715 (draw 1
        # is excluded by rnd, 0.999999 ~ 1): -0.9 - 0.2715 < -1, VI scales it by -0.9 + 1 = 0.1:
        # 0.02715. v' = -0.9 + 0.03 - 0.02715 = -0.89715
        (-0.9, [0.2, 0.4, 0.999999, 0.9], -0.89715),
        # both extreme: v = 1, rPos scaled by 0 -> 0; rNeg = 0.3 (0.25 + 0.25) / 2 = 0.075
        (1.0, [0.7, 0.7, 0.5, 0.5], 0.925),
    ],
)
def test_squared_reading_bound_rules_by_hand(v, draws, expected):
    """V and VI shrink a perturbation that would cross a bound (worked by hand)."""
    p = ExplorationParams(radius_max=0.6, noise="squared")
    out = randomise([v], 0.0, p, ScriptedRandom(uniform=draws))
    assert out[0] == pytest.approx(expected, abs=1e-5)


@settings(max_examples=200, deadline=None)
@given(
    v=st.floats(-1.0, 1.0),
    draws=st.lists(st.floats(0.0, 1.0, exclude_max=True), min_size=4, max_size=4),
    evaluation=st.floats(-50.0, 50.0),
)
def test_squared_reading_moves_at_most_the_radius(v, draws, evaluation):
    """Property: with radius <= 0.6 on [-1, 1], the result is in bounds and within the radius."""
    p = ExplorationParams(radius_max=0.6, noise="squared")
    out = randomise([v], evaluation, p, ScriptedRandom(uniform=draws))[0]
    assert -1.0 <= out <= 1.0
    assert abs(out - v) <= noise_radius(evaluation, p) + 1e-12


# -- bidirectional optimisation (3.4.4) ----------------------------------------------


def test_optimise_by_hand():
    # gain = gradient_smooth * fac = 0.05 * 10 = 0.5; step = executed - stored = (0.3, 0.3)
    # stored + step * 0.5 = (0.2 + 0.15, -0.4 + 0.15) = (0.35, -0.25): towards the probe
    assert optimise([0.2, -0.4], [0.5, -0.1], 0.05 * 10, -1, 1) == pytest.approx([0.35, -0.25])
    # negative gain -1: (0.2 - 0.3, -0.4 - 0.3) = (-0.1, -0.7): away from the probe
    assert optimise([0.2, -0.4], [0.5, -0.1], -1.0, -1, 1) == pytest.approx([-0.1, -0.7])
    # gain 1: onto the probe; gain 0: unchanged
    assert optimise([0.2, -0.4], [0.5, -0.1], 1.0, -1, 1) == pytest.approx([0.5, -0.1])
    assert optimise([0.2, -0.4], [0.5, -0.1], 0.0, -1, 1) == [0.2, -0.4]


def test_optimise_keeps_inside_bounds():
    # 0.9 + 0.1 * 3 = 1.2 -> 1 (0.5 + 0.1 * 3 = 0.8 is inside);  0.5 + 0.1 * -20 = -1.5 -> -1
    assert optimise([0.9, 0.5], [1.0, 0.6], 3.0, -1.0, 1.0) == pytest.approx([1.0, 0.8])
    assert optimise([0.5], [0.6], -20.0, -1, 1) == [-1.0]
    with pytest.raises(ValueError):
        optimise([0.1, 0.2], [0.1], 1.0, -1, 1)


# -- the motor level as a whole: invariants only (its tuning is in progress) ---------


@settings(max_examples=25, deadline=None)
@given(
    deltas=st.lists(st.floats(-0.05, 0.05), min_size=1, max_size=300),
    seed=st.integers(0, 1000),
    noise=st.sampled_from(["squared", "gaussian"]),
)
def test_motor_level_keeps_its_map_valid(deltas, seed, noise):
    settings_ = MotorSettings.from_mapping({"exploration": {"noise": noise}})
    level = MotorMap(settings_)
    rng = RandomStream(seed)
    for i, delta in enumerate(deltas):
        cmd = level.step(delta, math.sin(i / 10), rng)
        assert len(cmd) == 2 and all(-1.0 <= c <= 1.0 for c in cmd)
        assert level.active in level.map
    _, vecs = level.map.vectors()
    assert ((vecs >= -1.0) & (vecs <= 1.0)).all()
    assert all(u != v for u, v, _ in level.map.edges())
    assert set(level.map.orphans()) <= {level.active}
