"""Link frames and collision segments of many configurations, laid out for elementwise numpy.

The clearance model evaluates every configuration of a chunk with the same few
elementwise operations, so its arrays keep the configuration axis last and contiguous
("structure of arrays"): a rotation is ``(3 columns, 3 rows, N)``, a point ``(3, N)``.
The joint origins of a KUKA chain are signed permutations (±90° about x): their
products skip every zero term, which makes the forward kinematics here several times
cheaper than the general ``(..., 3, 3)`` matrix products of
:func:`pipeline.kinematics.forward.chain_frames` (tested equal to it to 1e-12).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.robots.model import SerialArm
from pipeline.types import FloatArray

_ZERO = 1e-15


@dataclass(frozen=True)
class LinkFrames:
    """World frames of the base (index 0) and links 1..n for N configurations.

    ``columns[f, k]`` is column ``k`` (``(3, N)``, base frame) of frame ``f``'s rotation,
    ``origins[f]`` its origin ``(3, N)`` (m).
    """

    columns: FloatArray  # (n + 1, 3, 3, N)
    origins: FloatArray  # (n + 1, 3, N)


def _combine(vectors: list[FloatArray], weights: FloatArray, out: FloatArray) -> None:
    """``out = Σ_j weights[j] · vectors[j]``, skipping zero weights and multiplications by ±1."""
    terms = [(float(w), v) for w, v in zip(weights, vectors, strict=True) if abs(w) > _ZERO]
    if not terms:
        out[...] = 0.0
        return
    w0, v0 = terms[0]
    if w0 == 1.0:
        out[...] = v0
    elif w0 == -1.0:
        np.negative(v0, out=out)
    else:
        np.multiply(v0, w0, out=out)
    for w, v in terms[1:]:
        if w == 1.0:
            out += v
        elif w == -1.0:
            out -= v
        else:
            out += w * v


def link_frames(arm: SerialArm, q_t: FloatArray, origins_of: tuple[FloatArray, FloatArray] | None = None) -> LinkFrames:
    """Frames of ``arm`` at configurations ``q_t (n_joints, N)`` (rad; configurations last).

    ``origins_of``: the arm's joint origin rotations and translations, when already at hand.
    """
    n_joints, n = q_t.shape
    origin_rot, origin_pos = origins_of or (arm.origin_rotations(), arm.origin_translations())
    cos_q, sin_q = np.cos(q_t), np.sin(q_t)
    columns = np.empty((n_joints + 1, 3, 3, n))
    origins = np.empty((n_joints + 1, 3, n))
    columns[0] = np.eye(3)[:, :, None]
    origins[0] = 0.0
    fixed = np.empty((3, 3, n))
    for i in range(n_joints):
        prev = [columns[i, k] for k in range(3)]
        _combine(prev, origin_pos[i], origins[i + 1])
        origins[i + 1] += origins[i]
        for k in range(3):
            _combine(prev, origin_rot[i][:, k], fixed[k])
        c, s = cos_q[i], sin_q[i]
        col = columns[i + 1]
        np.multiply(fixed[0], c, out=col[0])
        col[0] += fixed[1] * s
        np.multiply(fixed[1], c, out=col[1])
        col[1] -= fixed[0] * s
        col[2] = fixed[2]
    return LinkFrames(columns, origins)


def place_points(frames: LinkFrames, frame: np.ndarray, local: FloatArray) -> FloatArray:
    """World points ``(M, 3, N)`` of points ``local (M, 3)`` fixed in frames ``frame (M,)`` (m)."""
    n = frames.origins.shape[-1]
    out = np.empty((local.shape[0], 3, n))
    for m in range(local.shape[0]):
        f = int(frame[m])
        _combine([frames.columns[f, k] for k in range(3)], local[m], out[m])
        out[m] += frames.origins[f]
    return out
