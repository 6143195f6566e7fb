"""JsonTemplate: the canonical bytes of the whole object, whatever the skeleton and the numbers."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeline.record.json_codec import canonical_bytes
from pipeline.record.json_template import JsonTemplate, constant_columns, float_texts, slot

_FLOATS = st.floats(allow_nan=False, allow_infinity=False)
_KEYS = st.text(alphabet='abz_%@"\\é', min_size=1, max_size=6)


def _skeletons(slots: int) -> st.SearchStrategy[object]:
    leaves = st.one_of(
        st.integers(0, slots - 1).map(slot),
        _FLOATS,
        st.integers(-5, 5),
        st.text(alphabet='ab%s"é', max_size=4),
        st.none(),
        st.booleans(),
    )
    return st.recursive(
        leaves,
        lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(_KEYS, inner, max_size=4)),
        max_leaves=20,
    )


def _filled(skeleton: object, numbers: list[float]) -> object:
    if isinstance(skeleton, str) and skeleton.startswith("@@slot"):
        return numbers[int(skeleton.removeprefix("@@slot").removesuffix("@@"))]
    if isinstance(skeleton, list):
        return [_filled(item, numbers) for item in skeleton]
    if isinstance(skeleton, dict):
        return {key: _filled(value, numbers) for key, value in skeleton.items()}
    return skeleton


@settings(max_examples=200, deadline=None)
@given(skeleton=_skeletons(5), numbers=st.lists(_FLOATS, min_size=5, max_size=5))
def test_a_filled_template_is_the_canonical_bytes_of_the_filled_object(skeleton: object, numbers: list[float]) -> None:
    template = JsonTemplate(skeleton)
    assert template.fill(float_texts(np.array(numbers))) == canonical_bytes(_filled(skeleton, numbers))


def test_float_texts_and_constant_columns_keep_the_sign_of_zero() -> None:
    values = np.array([[0.0, -0.0, 1.5, 5e-324], [0.0, 0.0, 1.5, 5e-324]])
    assert constant_columns(values).tolist() == [True, False, True, True]
    assert float_texts(values[0]) == ["0.0", "-0.0", "1.5", "5e-324"]
    assert float_texts(np.array([math.pi])) == [repr(math.pi)]
