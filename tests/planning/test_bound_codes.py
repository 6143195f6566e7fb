"""The order-preserving 16-bit codes of the relaxed bounds: monotone, −inf apart, the stated resolution."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.planning.bound_codes import LARGEST_CODE, BoundCodes

_FLOATS = st.floats(allow_nan=False, width=64)
_RANGES = st.tuples(st.floats(-1e9, 1e9), st.floats(-1e9, 1e9)).map(sorted)


@settings(max_examples=300, deadline=None)
@given(_RANGES, st.lists(_FLOATS, min_size=2, max_size=40))
def test_codes_keep_the_order_of_the_values(span: list[float], values: list[float]) -> None:
    """``x ≤ y`` gives ``code(x) ≤ code(y)``, for values inside and beyond the span, ±0, ±inf and subnormals."""
    coding = BoundCodes.spanning(*span)
    ordered = np.sort(np.array(values + [0.0, -0.0, math.inf, -math.inf, 5e-324, -5e-324, 1e300, -1e300]))
    codes = coding.encode(ordered).astype(np.int64)
    assert np.all(np.diff(codes) >= 0)
    assert codes[0] == 0 and np.all(codes[ordered > -math.inf] >= 1) and codes.max() <= LARGEST_CODE
    assert coding.encode(np.array([-0.0]))[0] == coding.encode(np.array([0.0]))[0]


@settings(max_examples=200, deadline=None)
@given(_RANGES, st.floats(allow_nan=False, allow_infinity=False))
def test_a_bound_reaching_a_threshold_reaches_its_floor(span: list[float], threshold: float) -> None:
    """Every value at or above ``threshold`` has a code at or above :meth:`BoundCodes.floor`; at −inf the floor
    keeps every value but −inf."""
    coding = BoundCodes.spanning(*span)
    with np.errstate(over="ignore"):
        above = np.array([threshold, np.nextafter(threshold, math.inf), threshold + abs(threshold) + 1.0, math.inf])
    assert np.all(coding.encode(above) >= coding.floor(threshold))
    assert coding.floor(-math.inf) == 1 and coding.encode(np.array([-math.inf]))[0] == 0


@settings(max_examples=200, deadline=None)
@given(_RANGES, st.integers(2, LARGEST_CODE))
def test_the_lower_edge_of_a_code_is_its_least_value(span: list[float], code: int) -> None:
    coding = BoundCodes.spanning(*span)
    edge = coding.lower_edge(code)
    if math.isfinite(edge) and edge != 0.0:  # ±0 share a key: the edge of −0's code may be +0's
        below = float(np.nextafter(np.float32(edge), np.float32(-math.inf)))
        assert coding.encode(np.array([edge]))[0] == code
        assert coding.encode(np.array([below]))[0] == code - 1


@given(st.floats(1e-6, 1e6), st.floats(1.01, 1e6))
def test_inside_the_span_codes_resolve_the_stated_relative_width(low: float, ratio: float) -> None:
    """A code covers ``2^shift`` float32 values: two values a relative ``2^(shift − 22)`` apart differ in code."""
    coding = BoundCodes.spanning(low, low * ratio)
    width = 2.0 ** (coding.shift - 22)
    x = low * math.sqrt(ratio)
    assert coding.encode(np.array([x]))[0] < coding.encode(np.array([x * (1 + width)]))[0]
