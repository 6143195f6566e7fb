"""The trust region's radius update: exact on a parabola, bounded everywhere."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.planning.trust_region import next_radius


def _parabola_step(optimum: float, radius: float) -> tuple[float, float]:
    """Predicted (linear model) and achieved gain of a full step of ``radius`` from 0 towards the
    maximum of ``f(x) = −(x − optimum)²``."""
    predicted = 2.0 * optimum * radius  # f'(0)·radius
    achieved = optimum**2 - (radius - optimum) ** 2  # f(radius) − f(0)
    return predicted, achieved


@given(st.floats(0.1, 0.5), st.floats(0.01, 10.0))
def test_a_rejected_step_past_the_peak_of_a_parabola_shrinks_to_the_distance_of_the_peak(
    fraction: float, radius: float
) -> None:
    optimum = fraction * radius  # the step overshoots: no gain at all (fraction <= 1/2)
    predicted, achieved = _parabola_step(optimum, radius)
    out = next_radius(np.array(radius), np.array(radius), np.array(predicted), np.array(achieved), np.array(False), 1e9)
    np.testing.assert_allclose(out, optimum, rtol=1e-9)


@given(st.floats(0.5, 0.99), st.floats(0.01, 10.0))
def test_an_accepted_step_past_the_peak_becomes_the_distance_back_to_it(fraction: float, radius: float) -> None:
    optimum = fraction * radius
    predicted, achieved = _parabola_step(optimum, radius)
    accepted = np.array(achieved > 0.0)
    out = next_radius(np.array(radius), np.array(radius), np.array(predicted), np.array(achieved), accepted, 1e9)
    if achieved >= 0.5 * predicted:  # a good step: the radius doubles
        np.testing.assert_allclose(out, 2.0 * radius)
    else:
        np.testing.assert_allclose(out, max(radius - optimum, 0.1 * radius), rtol=1e-9)


def test_good_steps_double_up_to_the_cap_and_unknown_outcomes_halve() -> None:
    radius = np.array([0.3, 0.8, 0.8])
    out = next_radius(radius, radius, np.ones(3), np.array([0.9, 0.6, np.nan]), np.array([True, True, False]), 1.0)
    np.testing.assert_array_equal(out, [0.6, 1.0, 0.4])


@settings(max_examples=300)
@given(
    st.floats(1e-6, 2.0),
    st.floats(0.0, 1.0),
    st.floats(1e-12, 1e3),
    st.floats(-1e6, 1e3) | st.just(float("nan")),
    st.booleans(),
)
def test_the_radius_stays_within_its_bounds(
    radius: float, share: float, predicted: float, achieved: float, accepted: bool
) -> None:
    step = share * radius
    out = float(next_radius(np.array(radius), np.array(step), np.array(predicted), np.array(achieved),
                            np.array(accepted), 1.0))  # fmt: skip
    if not accepted:
        assert 0.0 < out <= 0.5 * radius
        assert out >= 0.1 * step or step == 0.0
    elif achieved >= 0.5 * predicted:
        assert out == min(1.0, 2.0 * radius)
    else:
        assert 0.1 * radius <= out <= radius
