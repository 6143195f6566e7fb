"""The compiled branch flips against numpy's formulation, bit for bit; the frame signs read once per arm."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.kinematics import branches
from pipeline.kinematics.branches import _FLIP_SHIFT, _FLIP_SIGN, branch_signs, flip
from pipeline.robots.iiwa import IIWA14


def numpy_flip(q: np.ndarray, branch: np.ndarray) -> np.ndarray:
    """The former formulation of :func:`flip`, array by array."""
    flipped = q * _FLIP_SIGN[branch] + _FLIP_SHIFT[branch]
    out: np.ndarray = np.pi - np.mod(np.pi - flipped, 2.0 * np.pi)
    return out


def _hard_angles(seed: int, count: int) -> np.ndarray:
    """Random angles with the wrap points, signed zeros, huge values and NaN/±inf mixed in (rad)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-4.0, 4.0, (count, 7))
    special = np.array(
        [0.0, -0.0, np.pi, -np.pi, 2 * np.pi, -2 * np.pi, np.nextafter(np.pi, 0), np.nextafter(-np.pi, 0),
         3 * np.pi, 1e-300, -1e-300, 1e17, -1e17, np.nan, np.inf, -np.inf]
    )  # fmt: skip
    pick = rng.uniform(size=q.shape) < 0.3
    q[pick] = rng.choice(special, size=int(pick.sum()))
    return q


def test_flips_equal_the_numpy_formulation_bit_for_bit() -> None:
    q = _hard_angles(7, 40_000)
    branch = np.random.default_rng(8).integers(0, 8, q.shape[0])
    with np.errstate(invalid="ignore"):
        want = numpy_flip(q, branch)
    ours = flip(q, branch)
    assert ours.tobytes() == want.tobytes()  # NaN and the sign of zero included


@pytest.mark.parametrize(
    ("q_shape", "branch_shape"), [((7,), ()), ((5, 7), ()), ((5, 1, 7), (8,)), ((1, 7), (3, 4)), ((3, 4, 7), (3, 4))]
)
def test_flips_broadcast_like_numpy(q_shape: tuple[int, ...], branch_shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(9)
    q = rng.uniform(-3.0, 3.0, q_shape)
    branch = rng.integers(0, 8, branch_shape)
    want = numpy_flip(q, branch)
    ours = flip(q, branch if branch_shape else int(branch))
    assert ours.shape == want.shape and ours.tobytes() == want.tobytes()


def test_frame_signs_are_read_once_per_arm() -> None:
    first = branch_signs(IIWA14)
    assert branch_signs(IIWA14) is first
    assert np.array_equal(branches._read_signs(IIWA14).link_axes, first.link_axes)
    assert not first.link_axes.flags.writeable
